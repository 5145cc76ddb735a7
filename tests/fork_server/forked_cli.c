/*
 * forked_cli.c — `sunlit-forked`, the tests' stand-in for the `sunlit`
 * program: it runs its command line in a child of the fork server
 * (fork_server.c) named by SUNLIT_FORK_SERVER, and ends as that command
 * ended (its exit status, or death by its signal). It hands over its
 * standard input, output and error, its working folder, environment, umask,
 * resource limits and signal mask; it passes on the signals a test or a
 * timeout sends it, and a SIGKILL of it kills the command (the server sees
 * the connection close).
 *
 * With no server to reach, or when the server says the command must start
 * as a program of its own, it becomes the real `sunlit` beside it (execv of
 * the same arguments), so it is never wrong, only slower.
 *
 * It links neither the library nor OpenImageIO: its own start costs a few
 * milliseconds.
 */
#define _GNU_SOURCE

#include "fork_protocol.h"

#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

extern char **environ;

/* The signals a caller sends to stop or poke a program; each is passed on. */
static const int passed_on[] = {SIGHUP, SIGINT, SIGQUIT, SIGUSR1, SIGUSR2, SIGTERM, SIGALRM};

static int signal_pipe[2] = {-1, -1};

static void pass_on(int signal_number)
{
    int saved = errno;
    unsigned char number = (unsigned char)signal_number;
    (void)!write(signal_pipe[1], &number, 1);
    errno = saved;
}

/* Becomes the real program: `sunlit` in this executable's folder. */
static void run_yourself(char **argv)
{
    char self[PATH_MAX], program[PATH_MAX + 8];
    ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
    if (n > 0) {
        self[n] = '\0';
        char *slash = strrchr(self, '/');
        if (slash != NULL) {
            *slash = '\0';
            snprintf(program, sizeof program, "%s/sunlit", self);
            execv(program, argv);
            fprintf(stderr, "sunlit-forked: cannot run %s: %s\n", program, strerror(errno));
            exit(127);
        }
    }
    fprintf(stderr, "sunlit-forked: cannot find its own folder to run sunlit\n");
    exit(127);
}

/* Connects to the server; the socket, or -1 when there is none to reach. */
static int connect_to_server(void)
{
    const char *path = getenv(FORK_SERVER_SOCKET_VARIABLE);
    struct sockaddr_un address = {.sun_family = AF_UNIX};
    if (path == NULL || path[0] == '\0' || strlen(path) >= sizeof address.sun_path)
        return -1;
    strcpy(address.sun_path, path);
    int connection = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (connection < 0)
        return -1;
    if (connect(connection, (struct sockaddr *)&address, sizeof address) != 0) {
        close(connection);
        return -1;
    }
    return connection;
}

/* The request's strings: working folder, arguments, environment. */
static char *request_strings(char **argv, int argc, const char *cwd, size_t *size)
{
    size_t total = strlen(cwd) + 1;
    for (int i = 0; i < argc; ++i)
        total += strlen(argv[i]) + 1;
    for (char **entry = environ; *entry != NULL; ++entry)
        total += strlen(*entry) + 1;
    char *strings = malloc(total), *at = strings;
    if (strings == NULL)
        return NULL;
    at = stpcpy(at, cwd) + 1;
    for (int i = 0; i < argc; ++i)
        at = stpcpy(at, argv[i]) + 1;
    for (char **entry = environ; *entry != NULL; ++entry)
        at = stpcpy(at, *entry) + 1;
    *size = total;
    return strings;
}

/* Sends the request with descriptors 0, 1 and 2; 0, or -1. */
static int send_request(int connection, int argc, char **argv)
{
    char cwd[PATH_MAX];
    if (getcwd(cwd, sizeof cwd) == NULL)
        return -1;
    size_t size = 0;
    char *strings = request_strings(argv, argc, cwd, &size);
    if (strings == NULL || size > FORK_MAX_PAYLOAD_BYTES)
        return -1;
    struct fork_request request = {0};
    request.magic = FORK_PROTOCOL_MAGIC;
    request.argc = (uint32_t)argc;
    for (char **entry = environ; *entry != NULL; ++entry)
        ++request.envc;
    request.payload_bytes = (uint32_t)size;
    mode_t mask = umask(0);
    umask(mask);
    request.umask = (uint32_t)mask;
    request.limit_count = RLIMIT_NLIMITS;
    for (int i = 0; i < RLIMIT_NLIMITS; ++i)
        getrlimit(i, &request.limits[i]);
    sigset_t blocked;
    sigprocmask(SIG_SETMASK, NULL, &blocked);
    for (int number = 1; number < 64 && number < NSIG; ++number) {
        struct sigaction current;
        if (sigismember(&blocked, number) == 1)
            request.blocked_signals |= (uint64_t)1 << number;
        if (sigaction(number, NULL, &current) == 0 && current.sa_handler == SIG_IGN)
            request.ignored_signals |= (uint64_t)1 << number;
    }

    int streams[3] = {0, 1, 2};
    union {
        char bytes[CMSG_SPACE(sizeof streams)];
        struct cmsghdr align;
    } control;
    memset(&control, 0, sizeof control);
    struct iovec part = {&request, sizeof request};
    struct msghdr message = {0};
    message.msg_iov = &part;
    message.msg_iovlen = 1;
    message.msg_control = control.bytes;
    message.msg_controllen = sizeof control.bytes;
    struct cmsghdr *header = CMSG_FIRSTHDR(&message);
    header->cmsg_level = SOL_SOCKET;
    header->cmsg_type = SCM_RIGHTS;
    header->cmsg_len = CMSG_LEN(sizeof streams);
    memcpy(CMSG_DATA(header), streams, sizeof streams);
    ssize_t sent;
    do
        sent = sendmsg(connection, &message, MSG_NOSIGNAL);
    while (sent < 0 && errno == EINTR);
    int status = sent < 0 ? -1
                 : fork_transfer_all(connection, (char *)&request + sent,
                                     sizeof request - (size_t)sent, 1) |
                       fork_transfer_all(connection, strings, size, 1);
    free(strings);
    return status;
}

static int read_reply(int connection, struct fork_reply *reply)
{
    ssize_t n;
    do
        n = recv(connection, reply, sizeof *reply, MSG_WAITALL);
    while (n < 0 && errno == EINTR);
    return n == (ssize_t)sizeof *reply ? 0 : -1;
}

/* Ends this process as the command ended. */
static void end_as(int wait_status)
{
    if (WIFEXITED(wait_status))
        exit(WEXITSTATUS(wait_status));
    int number = WTERMSIG(wait_status);
    /* No core file of this stand-in for the command's crash. */
    struct rlimit no_core = {0, 0};
    setrlimit(RLIMIT_CORE, &no_core);
    signal(number, SIG_DFL);
    sigset_t only;
    sigemptyset(&only);
    sigaddset(&only, number);
    sigprocmask(SIG_UNBLOCK, &only, NULL);
    raise(number);
    exit(128 + number);
}

int main(int argc, char **argv)
{
    /* A closed standard stream cannot be handed over: the real program
     * starts with it closed. */
    for (int fd = 0; fd < 3; ++fd)
        if (fcntl(fd, F_GETFD) < 0)
            run_yourself(argv);
    int connection = connect_to_server();
    if (connection < 0)
        run_yourself(argv);
    if (pipe2(signal_pipe, O_CLOEXEC | O_NONBLOCK) != 0)
        run_yourself(argv);
    /* Installed before the request, so that a signal while the command
     * starts waits in the pipe instead of killing this process alone. */
    for (size_t i = 0; i < sizeof passed_on / sizeof passed_on[0]; ++i) {
        struct sigaction current;
        if (sigaction(passed_on[i], NULL, &current) == 0 && current.sa_handler == SIG_IGN)
            continue; /* ignored here, and so in the command */
        struct sigaction forward = {0};
        forward.sa_handler = pass_on;
        forward.sa_flags = SA_RESTART;
        sigemptyset(&forward.sa_mask);
        sigaction(passed_on[i], &forward, NULL);
    }
    struct fork_reply reply;
    if (send_request(connection, argc, argv) != 0 || read_reply(connection, &reply) != 0 ||
        reply.kind != FORK_STARTED) {
        /* Nothing has started: the real program can run the command. */
        close(connection);
        for (size_t i = 0; i < sizeof passed_on / sizeof passed_on[0]; ++i) {
            struct sigaction current;
            if (sigaction(passed_on[i], NULL, &current) == 0 && current.sa_handler == pass_on)
                signal(passed_on[i], SIG_DFL);
        }
        /* A signal caught meanwhile is the caller's: it ends this process
         * as it would have ended the real one. */
        unsigned char number;
        if (read(signal_pipe[0], &number, 1) == 1)
            raise(number);
        run_yourself(argv);
    }
    for (;;) {
        struct pollfd watched[2] = {{connection, POLLIN, 0}, {signal_pipe[0], POLLIN, 0}};
        if (poll(watched, 2, -1) < 0) {
            if (errno == EINTR)
                continue;
            break;
        }
        if (watched[1].revents & POLLIN) {
            unsigned char number;
            while (read(signal_pipe[0], &number, 1) == 1) {
                uint32_t wire = number;
                if (fork_transfer_all(connection, &wire, sizeof wire, 1) != 0)
                    break;
            }
        }
        if (watched[0].revents) {
            if (read_reply(connection, &reply) == 0 && reply.kind == FORK_ENDED)
                end_as(reply.wait_status);
            break;
        }
    }
    fprintf(stderr, "sunlit-forked: the fork server closed the connection before the command "
                    "ended\n");
    return 127;
}
