/*
 * fork_server.c — the tests' fork server for the `sunlit` program.
 *
 * Every start of `sunlit` costs about 0.46 CPU s before its first line of
 * work, three quarters of it the dynamic loader binding the 255 libraries
 * that Debian's OpenImageIO brings (docs/detection.md, "The start of a
 * process"); the Python tests start the program hundreds of times. This
 * server pays that once: started as `sunlit-fork-server --serve SOCKET`, it
 * loads the library and the CLI, listens on SOCKET, and for each connection
 * of its stand-in (forked_cli.c, which the tests run as their SUNLIT_CLI)
 * forks a child that takes the stand-in's standard streams, working folder,
 * environment, umask, resource limits and signal mask, and runs the CLI's
 * whole main (sunlit_cli_main) once. The wait status goes back to the
 * stand-in, which ends the same way; signals sent to the stand-in are
 * passed on, and a stand-in that dies (a timeout's SIGKILL) takes the
 * command with it.
 *
 * Forking is safe because no thread of this process is ever needed by a
 * command: nothing before sunlit_cli_main creates a device, a render or an
 * OpenImageIO thread pool. The one pool that loading starts (log4cplus's,
 * idle) is why a command ends with _exit (end_command).
 * What a fork cannot give is a fresh dynamic loader, so a command whose
 * environment changes what the loader or a sanitizer read at start
 * (loader_environment_differs) is told to run the real program.
 *
 * Run any other way (`sunlit-fork-server COMMAND ...`) it is the `sunlit`
 * program itself, since a forked command's /proc/self/exe is this file
 * (`sunlit farm` hands that path to its tasks when SUNLIT_CLI is unset).
 */
#define _GNU_SOURCE

#include "commands.h"
#include "fork_protocol.h"

#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/pidfd.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

/* Whether this build carries LeakSanitizer (with ASan, clang's default). */
#if defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(leak_sanitizer)
#define SUNLIT_FORK_LEAK_CHECK 1
#endif
#endif
#ifndef SUNLIT_FORK_LEAK_CHECK
#define SUNLIT_FORK_LEAK_CHECK 0
#endif

extern char **environ;

/* Variables read once, when a process starts: by the dynamic loader, by
 * glibc's allocator, by the sanitizer runtimes, by OpenImageIO's static
 * initialisation. A forked command has the server's values of them, so one
 * that asks for other values runs as a program of its own. */
static const char *const loader_prefixes[] = {
    "LD_", "GLIBC_TUNABLES=", "MALLOC_", "ASAN_OPTIONS=", "UBSAN_OPTIONS=", "LSAN_OPTIONS=",
    "TSAN_OPTIONS=", "OPENIMAGEIO_", "OIIO_",
};

static volatile sig_atomic_t stopping;

static void stop(int signal_number)
{
    (void)signal_number;
    stopping = 1;
}

static int is_loader_entry(const char *entry)
{
    for (size_t i = 0; i < sizeof loader_prefixes / sizeof loader_prefixes[0]; ++i)
        if (strncmp(entry, loader_prefixes[i], strlen(loader_prefixes[i])) == 0)
            return 1;
    return 0;
}

/* How many of `entries` hold loader variables, and whether each of them is in
 * `other` with the same value. */
static int loader_entries_within(char *const *entries, size_t count, char *const *other,
                                 size_t other_count, size_t *found)
{
    *found = 0;
    for (size_t i = 0; i < count; ++i) {
        if (!is_loader_entry(entries[i]))
            continue;
        ++*found;
        int matched = 0;
        for (size_t j = 0; j < other_count && !matched; ++j)
            matched = strcmp(entries[i], other[j]) == 0;
        if (!matched)
            return 0;
    }
    return 1;
}

/* Whether the command's environment and the server's differ in a loader
 * variable (one set, unset or valued otherwise). */
static int loader_environment_differs(char *const *command_env, size_t command_count)
{
    size_t server_count = 0;
    while (environ[server_count] != NULL)
        ++server_count;
    size_t in_command = 0, in_server = 0;
    if (!loader_entries_within(command_env, command_count, environ, server_count, &in_command))
        return 1;
    if (!loader_entries_within(environ, server_count, command_env, command_count, &in_server))
        return 1;
    return in_command != in_server;
}

static int send_reply(int connection, uint32_t kind, int32_t wait_status)
{
    struct fork_reply reply = {kind, wait_status};
    return send(connection, &reply, sizeof reply, MSG_NOSIGNAL) == (ssize_t)sizeof reply ? 0 : -1;
}

/* Receives the request's fixed part and its three descriptors, moved to
 * numbers above 2 so that placing them on 0, 1 and 2 cannot clobber one
 * another. 0, or -1. */
static int receive_request(int connection, struct fork_request *request, int streams[3])
{
    union {
        char bytes[CMSG_SPACE(3 * sizeof(int))];
        struct cmsghdr align;
    } control;
    struct iovec part = {request, sizeof *request};
    struct msghdr message = {0};
    message.msg_iov = &part;
    message.msg_iovlen = 1;
    message.msg_control = control.bytes;
    message.msg_controllen = sizeof control.bytes;
    ssize_t n;
    do
        n = recvmsg(connection, &message, MSG_CMSG_CLOEXEC);
    while (n < 0 && errno == EINTR);
    if (n <= 0)
        return -1;
    struct cmsghdr *header = CMSG_FIRSTHDR(&message);
    if (header == NULL || header->cmsg_level != SOL_SOCKET || header->cmsg_type != SCM_RIGHTS ||
        header->cmsg_len != CMSG_LEN(3 * sizeof(int)) || (message.msg_flags & MSG_CTRUNC))
        return -1;
    memcpy(streams, CMSG_DATA(header), 3 * sizeof(int));
    for (int i = 0; i < 3; ++i) {
        int moved = fcntl(streams[i], F_DUPFD_CLOEXEC, 3);
        close(streams[i]);
        streams[i] = moved;
    }
    if (streams[0] < 0 || streams[1] < 0 || streams[2] < 0)
        return -1;
    return fork_transfer_all(connection, (char *)request + n, sizeof *request - (size_t)n, 0);
}

/* Ends a forked command with `status` once its streams are flushed, with
 * _exit, not exit: the libraries' destructors would wait for threads that
 * only the server has. liblog4cplus, which OpenImageIO's DICOM reader
 * (DCMTK) brings, starts a pool of four threads when it is loaded, and its
 * destructor joins them; in a fork they do not exist and it waits forever.
 * (No leak check is lost: a server never runs with one on, serve.) */
static void end_command(int status)
{
    fflush(NULL);
    _exit(status);
}

/* In the forked child: become the command the stand-in would have run, and
 * run it. Never returns. */
static void run_command(const struct fork_request *request, const int streams[3], char *cwd,
                        char **argv, char **env, const sigset_t *blocked,
                        const sigset_t *ignored)
{
    for (int i = 0; i < 3; ++i)
        if (dup2(streams[i], i) < 0)
            _exit(127);
    for (int i = 0; i < 3; ++i)
        close(streams[i]);
    for (int number = 1; number < NSIG; ++number)
        if (number != SIGKILL && number != SIGSTOP)
            signal(number, sigismember(ignored, number) == 1 ? SIG_IGN : SIG_DFL);
    sigprocmask(SIG_SETMASK, blocked, NULL);
    environ = env;
    umask((mode_t)request->umask);
    /* A limit above this server's hard one cannot be raised (EPERM) and is
     * left at the server's: commands then run with the lower of the two. */
    for (int i = 0; i < RLIMIT_NLIMITS; ++i)
        setrlimit(i, &request->limits[i]);
    if (chdir(cwd) != 0) {
        fprintf(stderr, "sunlit: cannot enter the working folder %s: %s\n", cwd,
                strerror(errno));
        end_command(127);
    }
    int status = sunlit_cli_main((int)request->argc, argv);
    end_command(status);
}

/* The signals whose dispositions and mask travel in the request, one bit per
 * signal number below 64. */
static void signal_set_from_bits(uint64_t bits, sigset_t *set)
{
    sigemptyset(set);
    for (int number = 1; number < 64 && number < NSIG; ++number)
        if (bits & ((uint64_t)1 << number))
            sigaddset(set, number);
}

/* One connection, in a child of the server: read the request, fork the
 * command, pass signals on until it ends, send its wait status. Returns the
 * handler's exit status. */
static int handle(int connection)
{
    signal(SIGCHLD, SIG_DFL);
    signal(SIGTERM, SIG_DFL);
    signal(SIGINT, SIG_DFL);

    struct fork_request request;
    int streams[3] = {-1, -1, -1};
    if (receive_request(connection, &request, streams) != 0 ||
        request.magic != FORK_PROTOCOL_MAGIC || request.limit_count != RLIMIT_NLIMITS ||
        request.payload_bytes == 0 || request.payload_bytes > FORK_MAX_PAYLOAD_BYTES ||
        request.argc == 0 || request.argc > request.payload_bytes ||
        request.envc > request.payload_bytes)
        return 1;
    char *payload = malloc(request.payload_bytes);
    char **argv = calloc((size_t)request.argc + 1, sizeof *argv);
    char **env = calloc((size_t)request.envc + 1, sizeof *env);
    if (payload == NULL || argv == NULL || env == NULL ||
        fork_transfer_all(connection, payload, request.payload_bytes, 0) != 0 ||
        payload[request.payload_bytes - 1] != '\0')
        return 1;
    /* The strings in order: working folder, arguments, environment. */
    size_t wanted = 1 + (size_t)request.argc + request.envc, found = 0;
    char *cwd = payload;
    for (char *at = payload; at < payload + request.payload_bytes; at += strlen(at) + 1, ++found) {
        if (found >= 1 && found <= request.argc)
            argv[found - 1] = at;
        else if (found > request.argc && found < wanted)
            env[found - 1 - request.argc] = at;
    }
    if (found != wanted)
        return 1;

    if (loader_environment_differs(env, request.envc))
        return send_reply(connection, FORK_RUN_YOURSELF, 0) == 0 ? 0 : 1;

    sigset_t blocked, ignored;
    signal_set_from_bits(request.blocked_signals, &blocked);
    signal_set_from_bits(request.ignored_signals, &ignored);
    pid_t command = fork();
    if (command < 0)
        return 1;
    if (command == 0) {
        close(connection);
        run_command(&request, streams, cwd, argv, env, &blocked, &ignored);
    }
    for (int i = 0; i < 3; ++i)
        close(streams[i]);
    int ended = pidfd_open(command, 0);
    if (ended < 0 || send_reply(connection, FORK_STARTED, 0) != 0) {
        kill(command, SIGKILL);
        waitpid(command, NULL, 0);
        return 1;
    }
    for (;;) {
        struct pollfd watched[2] = {{connection, POLLIN, 0}, {ended, POLLIN, 0}};
        if (poll(watched, 2, -1) < 0) {
            if (errno == EINTR)
                continue;
            break;
        }
        if (watched[1].revents) {
            int status = 0;
            while (waitpid(command, &status, 0) < 0 && errno == EINTR)
                ;
            return send_reply(connection, FORK_ENDED, status) == 0 ? 0 : 1;
        }
        if (watched[0].revents) {
            uint32_t number;
            ssize_t n = recv(connection, &number, sizeof number, MSG_WAITALL);
            if (n != (ssize_t)sizeof number)
                break; /* the stand-in is gone: so is its command */
            if (number > 0 && number < (uint32_t)NSIG)
                kill(command, (int)number);
        }
    }
    kill(command, SIGKILL);
    waitpid(command, NULL, 0);
    return 1;
}

/* Whether the sanitizer options leave LeakSanitizer's check on (its default
 * under ASan): the last detect_leaks of ASAN_OPTIONS and LSAN_OPTIONS. */
static int leak_check_wanted(void)
{
    int wanted = SUNLIT_FORK_LEAK_CHECK;
    const char *variables[] = {"ASAN_OPTIONS", "LSAN_OPTIONS"};
    for (int i = 0; i < 2; ++i) {
        const char *options = getenv(variables[i]), *at = options;
        while (at != NULL && (at = strstr(at, "detect_leaks=")) != NULL) {
            at += strlen("detect_leaks=");
            wanted = *at != '0';
        }
    }
    return wanted && SUNLIT_FORK_LEAK_CHECK;
}

static int serve(const char *path)
{
    /* LeakSanitizer cannot check a fork of this server: its registry holds
     * the server's threads (log4cplus's pool), which the fork has not, and
     * it reports them as running threads it could not stop. A run that
     * wants leak checks starts the program itself (with_fork_server.sh
     * carries on without a server). */
    if (leak_check_wanted()) {
        fprintf(stderr, "sunlit-fork-server: refused: LeakSanitizer is on (detect_leaks), and "
                        "a forked command cannot be checked for leaks\n");
        return 1;
    }
    /* Bound under a name of its own and renamed once it listens: a
     * stand-in that finds the socket can connect (between bind and listen
     * it would be refused and start the program itself). */
    struct sockaddr_un address = {.sun_family = AF_UNIX};
    int length = snprintf(address.sun_path, sizeof address.sun_path, "%s.binding", path);
    if (length < 0 || (size_t)length >= sizeof address.sun_path) {
        fprintf(stderr, "sunlit-fork-server: the socket path %s is too long\n", path);
        return 2;
    }
    /* Every command is waited for through a pidfd (Linux 5.3): without one
     * this server cannot run any, so it refuses to start. */
    int self = pidfd_open(getpid(), 0);
    if (self < 0) {
        fprintf(stderr, "sunlit-fork-server: no pidfd_open here: %s\n", strerror(errno));
        return 1;
    }
    close(self);
    int listener = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    unlink(address.sun_path);
    if (listener < 0 || bind(listener, (struct sockaddr *)&address, sizeof address) != 0 ||
        listen(listener, 128) != 0 || rename(address.sun_path, path) != 0) {
        fprintf(stderr, "sunlit-fork-server: cannot listen on %s: %s\n", path, strerror(errno));
        unlink(address.sun_path);
        return 1;
    }
    /* Handlers are reaped by the kernel; SIGTERM and SIGINT end the loop
     * (no SA_RESTART, so accept returns) and the server leaves normally, so
     * that a sanitizer build checks it for leaks. */
    signal(SIGCHLD, SIG_IGN);
    signal(SIGPIPE, SIG_IGN);
    struct sigaction ending = {0};
    ending.sa_handler = stop;
    sigemptyset(&ending.sa_mask);
    sigaction(SIGTERM, &ending, NULL);
    sigaction(SIGINT, &ending, NULL);

    long connections = 0;
    int status = 0;
    while (!stopping) {
        int connection = accept4(listener, NULL, NULL, SOCK_CLOEXEC);
        if (connection < 0) {
            if (errno == EINTR || errno == ECONNABORTED)
                continue;
            fprintf(stderr, "sunlit-fork-server: accept: %s\n", strerror(errno));
            status = 1;
            break;
        }
        pid_t handler = fork();
        if (handler == 0) {
            close(listener);
            _exit(handle(connection));
        }
        if (handler < 0)
            fprintf(stderr, "sunlit-fork-server: fork: %s\n", strerror(errno));
        else
            ++connections;
        close(connection);
    }
    close(listener);
    unlink(path);
    fprintf(stderr, "sunlit-fork-server: %ld commands\n", connections);
    return status;
}

int main(int argc, char **argv)
{
    if (argc == 3 && strcmp(argv[1], "--serve") == 0)
        return serve(argv[2]);
    return sunlit_cli_main(argc, argv);
}
