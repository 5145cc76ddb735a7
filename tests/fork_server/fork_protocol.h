/*
 * fork_protocol.h — what the tests' fork server (fork_server.c) and its
 * stand-in for the `sunlit` program (forked_cli.c) say to each other over a
 * Unix stream socket, one connection per command:
 *
 *   stand-in -> server  struct fork_request, with the stand-in's standard
 *                       input, output and error attached (SCM_RIGHTS, three
 *                       descriptors), then payload_bytes of NUL-terminated
 *                       strings: the working folder, the argc arguments, the
 *                       envc environment entries.
 *   server -> stand-in  struct fork_reply: FORK_STARTED, or FORK_RUN_YOURSELF
 *                       when the command must start as a program of its own
 *                       (fork_server.c, loader_environment_differs).
 *   stand-in -> server  while it runs: uint32_t signal numbers to deliver.
 *   server -> stand-in  struct fork_reply FORK_ENDED with the command's wait
 *                       status (waitpid), as the last message.
 *
 * Both ends are built from one tree, so the layout needs no versioning beyond
 * the magic number's check against a stale socket of another build.
 */
#ifndef SUNLIT_FORK_PROTOCOL_H
#define SUNLIT_FORK_PROTOCOL_H

#include <errno.h>
#include <stddef.h>
#include <stdint.h>
#include <sys/resource.h>
#include <sys/socket.h>

#define FORK_PROTOCOL_MAGIC 0x4b464c53u /* "SLFK" */

/* The environment variable naming the server's socket. */
#define FORK_SERVER_SOCKET_VARIABLE "SUNLIT_FORK_SERVER"

/* Far above any real command line and environment (Linux caps them at a
 * quarter of the stack limit); a bigger request is refused as corrupt. */
#define FORK_MAX_PAYLOAD_BYTES (8u << 20)

struct fork_request {
    uint32_t magic;
    uint32_t argc;
    uint32_t envc;
    uint32_t payload_bytes;
    uint32_t umask;
    uint32_t limit_count; /* RLIMIT_NLIMITS of the stand-in */
    /* Bit n for signal n below 64: what exec would have kept of the
     * stand-in's (its blocked signals, and those it ignores). */
    uint64_t blocked_signals;
    uint64_t ignored_signals;
    struct rlimit limits[RLIMIT_NLIMITS];
};

enum fork_reply_kind { FORK_STARTED = 1, FORK_RUN_YOURSELF = 2, FORK_ENDED = 3 };

struct fork_reply {
    uint32_t kind;
    int32_t wait_status; /* FORK_ENDED only */
};

/* Moves exactly `size` bytes over `socket`: sends them (sending != 0) or
 * receives them. 0, or -1 on an error or an early end. Sending never raises
 * SIGPIPE (MSG_NOSIGNAL): a closed peer is an error like any other. */
static inline int fork_transfer_all(int socket, void *buffer, size_t size, int sending)
{
    char *at = buffer;
    while (size > 0) {
        ssize_t n = sending ? send(socket, at, size, MSG_NOSIGNAL) : recv(socket, at, size, 0);
        if (n < 0 && errno == EINTR)
            continue;
        if (n <= 0)
            return -1;
        at += n;
        size -= (size_t)n;
    }
    return 0;
}

#endif
