/*
 * test_healthcheck.c HANDPOSE - `handpose healthcheck` against scripted servers on 127.0.0.1:0
 * (200, other statuses, split status lines, silence, garbage, early close, refused port), its
 * argument errors (exit 2), and against a real `handpose serve` before and after SIGTERM.
 */
#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <pthread.h>
#include <signal.h>
#include <spawn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "hp_test.h"

extern char **environ;
static const char *hp;
static char tmpdir[] = "/tmp/hp-health-XXXXXX";

/* One scripted connection: the reply is sent in `nparts` pieces 50 ms apart, then the server
 * closes; with `hold` it instead stays silent until the client hangs up (at most 30 s). The
 * request is kept for the checks. */
typedef struct script {
    int lfd;
    const char *parts[3];
    int nparts, hold;
    char request[1024];
} script;

static void sleep_ms(int ms) {
    struct timespec ts = {ms / 1000, (long)(ms % 1000) * 1000000};
    nanosleep(&ts, NULL);
}

static double now_s(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + ts.tv_nsec / 1e9;
}

static void *serve_script(void *arg) {
    script *s = arg;
    int fd = accept(s->lfd, NULL, NULL);
    if (fd < 0) return NULL;
    size_t got = 0;
    struct timeval tv = {1, 0};
    setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    while (got < sizeof s->request - 1 && !strstr(s->request, "\r\n\r\n")) {
        ssize_t r = recv(fd, s->request + got, sizeof s->request - 1 - got, 0);
        if (r <= 0) break;
        got += (size_t)r;
        s->request[got] = 0;
    }
    for (int i = 0; i < s->nparts; i++) {
        if (i) sleep_ms(50);
        send(fd, s->parts[i], strlen(s->parts[i]), MSG_NOSIGNAL);
    }
    char c;
    for (int i = 0; s->hold && i < 30 && recv(fd, &c, 1, 0) < 0; i++) continue; /* 1 s each */
    close(fd);
    return NULL;
}

static int listen_any(int *port) {
    struct sockaddr_in a = {.sin_family = AF_INET, .sin_addr.s_addr = htonl(INADDR_LOOPBACK)};
    socklen_t al = sizeof a;
    int fd = socket(AF_INET, SOCK_STREAM, 0);
    REQUIRE(fd >= 0 && !bind(fd, (struct sockaddr *)&a, sizeof a) && !listen(fd, 4));
    REQUIRE(!getsockname(fd, (struct sockaddr *)&a, &al));
    *port = ntohs(a.sin_port);
    return fd;
}

/* Runs handpose with args; exit code (-1 if it did not exit), stderr in `err`, elapsed time. */
static int run(const char *const *args, char *err, size_t errlen, double *secs) {
    char path[64];
    snprintf(path, sizeof path, "%s/stderr", tmpdir);
    const char *argv[16] = {hp};
    int n = 1;
    while (args[n - 1] && n < 15) argv[n] = args[n - 1], n++;
    argv[n] = NULL;
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 2, path, O_WRONLY | O_CREAT | O_TRUNC, 0600);
    pid_t pid;
    double t0 = now_s();
    int rc = posix_spawn(&pid, hp, &fa, NULL, (char *const *)argv, environ), st = 0;
    posix_spawn_file_actions_destroy(&fa);
    REQUIRE(rc == 0 && waitpid(pid, &st, 0) == pid);
    if (secs) *secs = now_s() - t0;
    FILE *f = fopen(path, "r");
    size_t got = f ? fread(err, 1, errlen - 1, f) : 0;
    err[got] = 0;
    if (f) fclose(f);
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

/* healthcheck against one scripted connection: the exit code; stderr in err. */
static int against(script *s, const char *timeout, char *err, size_t errlen, double *secs) {
    int port;
    s->lfd = listen_any(&port);
    s->request[0] = 0;
    char url[64];
    snprintf(url, sizeof url, "http://127.0.0.1:%d/healthz", port);
    pthread_t th;
    REQUIRE(!pthread_create(&th, NULL, serve_script, s));
    const char *args[] = {"healthcheck", "--url", url, "--timeout", timeout, NULL};
    int rc = run(args, err, errlen, secs);
    pthread_join(th, NULL);
    close(s->lfd);
    return rc;
}

static void scripted(void) {
    char err[1024];
    double secs;
    script ok = {.parts = {"HTTP/1.1 200 OK\r\nContent-Length: 2\r\n\r\nok"}, .nparts = 1};
    CHECKF(against(&ok, "3", err, sizeof err, NULL) == 0, "200: %s", err);
    CHECKF(!strncmp(ok.request, "GET /healthz HTTP/1.0\r\n", 23), "request: %s", ok.request);
    /* RFC 9110: the port is part of Host unless it is 80 (the server listens elsewhere) */
    const char *host = strstr(ok.request, "\r\nHost: 127.0.0.1:");
    CHECKF(host && host[18] >= '1' && host[18] <= '9' &&
               host[18 + strspn(host + 18, "0123456789")] == '\r',
           "request: %s", ok.request);
    CHECK(err[0] == 0); /* success is quiet */

    script split = {.parts = {"HTTP/1.0 2", "00 OK\r\n", "\r\n"}, .nparts = 3};
    CHECKF(against(&split, "3", err, sizeof err, NULL) == 0, "split 200: %s", err);

    script bare = {.parts = {"HTTP/1.1 200"}, .nparts = 1};
    CHECKF(against(&bare, "3", err, sizeof err, NULL) == 0, "200 at EOF: %s", err);

    script down = {.parts = {"HTTP/1.1 503 Service Unavailable\r\n\r\n"}, .nparts = 1};
    CHECK(against(&down, "3", err, sizeof err, NULL) == 1 && strstr(err, "HTTP status 503"));

    script redirect = {.parts = {"HTTP/1.1 301 Moved\r\nLocation: /x\r\n\r\n"}, .nparts = 1};
    CHECK(against(&redirect, "3", err, sizeof err, NULL) == 1 && strstr(err, "status 301"));

    script wide = {.parts = {"HTTP/1.1 2000 OK\r\n\r\n"}, .nparts = 1};
    CHECK(against(&wide, "3", err, sizeof err, NULL) == 1 && strstr(err, "not an HTTP status"));

    script garbage = {.parts = {"SSH-2.0-OpenSSH_9.2\r\n"}, .nparts = 1};
    CHECK(against(&garbage, "3", err, sizeof err, NULL) == 1 && strstr(err, "SSH-2.0"));

    script hangup = {.nparts = 0};
    CHECK(against(&hangup, "3", err, sizeof err, NULL) == 1 && strstr(err, "not an HTTP status"));

    /* A server that accepts and says nothing until the client leaves: unhealthy by the client's
     * own timeout (the bound leaves room for a loaded machine, far below the server's 30 s). */
    script silent = {.nparts = 0, .hold = 1};
    CHECK(against(&silent, "0.5", err, sizeof err, &secs) == 1 && strstr(err, "timeout"));
    CHECKF(secs >= 0.45 && secs < 15, "silent server: %.2f s for a 0.5 s timeout", secs);
}

static void refused_and_arguments(void) {
    char err[1024], url[64];
    int port, fd = listen_any(&port);
    close(fd); /* the port is now closed */
    snprintf(url, sizeof url, "http://127.0.0.1:%d/healthz", port);
    const char *refused[] = {"healthcheck", "--url", url, NULL};
    CHECK(run(refused, err, sizeof err, NULL) == 1 && strstr(err, "refused"));

    static const char *bad[][6] = {
        {"healthcheck", "--url", "https://127.0.0.1/healthz", NULL},
        {"healthcheck", "--url", "http://127.0.0.1:0/", NULL},
        {"healthcheck", "--url", "http://:8080/", NULL},
        {"healthcheck", "--url", "http://127.0.0.1:80x/", NULL},
        {"healthcheck", "--url", "http://[::1/", NULL},
        {"healthcheck", "--url", "http://h/a b", NULL},
        {"healthcheck", "--timeout", "-1", NULL},
        {"healthcheck", "--timeout", "3s", NULL},
        {"healthcheck", "--bogus", NULL},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        int rc = run(bad[i], err, sizeof err, NULL);
        CHECKF(rc == 2 && strstr(err, "handpose healthcheck: "), "%s %s: rc %d, %s", bad[i][1],
               bad[i][2] ? bad[i][2] : "", rc, err);
    }
}

/* The real service: healthy while it serves, a 404 path is not healthy, nothing after SIGTERM. */
static void real_server(void) {
    char err[1024], db[64], log[64], url[80], line[512];
    snprintf(db, sizeof db, "%s/h.db", tmpdir);
    snprintf(log, sizeof log, "%s/serve.log", tmpdir);
    const char *build[] = {"build", "--out", db, "--views", "4", "--no-index", NULL};
    int built = run(build, err, sizeof err, NULL);
    CHECKF(built == 0, "build: %s", err);
    REQUIRE(built == 0);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 2, log, O_WRONLY | O_CREAT | O_TRUNC, 0600);
    const char *argv[] = {hp, "serve", "--db", db, "--listen", "127.0.0.1:0", NULL};
    pid_t pid;
    REQUIRE(!posix_spawn(&pid, hp, &fa, NULL, (char *const *)argv, environ));
    posix_spawn_file_actions_destroy(&fa);
    int port = 0;
    for (int i = 0; i < 100 && !port; i++) {
        sleep_ms(50);
        FILE *f = fopen(log, "r");
        while (f && fgets(line, sizeof line, f))
            if (strstr(line, "(port ")) port = atoi(strstr(line, "(port ") + 6);
        if (f) fclose(f);
    }
    REQUIRE(port > 0);
    snprintf(url, sizeof url, "http://127.0.0.1:%d/healthz", port);
    const char *up[] = {"healthcheck", "--url", url, NULL};
    CHECKF(run(up, err, sizeof err, NULL) == 0, "serving: %s", err);
    snprintf(url, sizeof url, "http://localhost:%d/nowhere", port);
    CHECK(run(up, err, sizeof err, NULL) == 1 && strstr(err, "HTTP status 404"));
    int st;
    kill(pid, SIGTERM);
    REQUIRE(waitpid(pid, &st, 0) == pid);
    snprintf(url, sizeof url, "http://127.0.0.1:%d/healthz", port);
    CHECK(run(up, err, sizeof err, NULL) == 1);
}

int main(int argc, char **argv) {
    REQUIRE(argc == 2);
    hp = argv[1];
    REQUIRE(mkdtemp(tmpdir));
    scripted();
    refused_and_arguments();
    real_server();
    char cmd[128];
    snprintf(cmd, sizeof cmd, "rm -rf %s", tmpdir);
    CHECK(system(cmd) == 0);
    return hp_test_report("test_healthcheck");
}
