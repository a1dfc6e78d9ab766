/*
 * cli_file.c - the subcommands' input and output files (cli.h).
 *
 * An output replaces a regular file atomically: a temporary file made with mkstemp in the
 * target's directory (never a name an other user could plant a link at), written, synced, given
 * the permission bits the target had (not set-user-ID or set-group-ID: the new file has a new
 * owner) or the umask's default, and renamed over it; other hard links keep the old contents. A
 * symbolic link is followed, so the file it names is replaced and the link stays. A target that
 * is not a regular file (a terminal, a pipe, /dev/null) cannot be replaced by a rename and is
 * written in place, and so is a descriptor named as a file (/dev/stdout, /dev/fd/N,
 * /proc/self/fd/N, however its directory is spelled): it may be a pipe or a file opened for
 * appending, which a rename would lose.
 */
#define _GNU_SOURCE /* mkostemp */
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <pthread.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "cli.h"

static int write_all(int fd, const char *data, size_t len) {
    while (len) {
        ssize_t w = write(fd, data, len);
        if (w < 0 && errno == EINTR) continue;
        if (w <= 0) return -1;
        data += w, len -= (size_t)w;
    }
    return 0;
}

static int write_stdout(const char *data, size_t len) {
    if (fwrite(data, 1, len, stdout) != len || fflush(stdout)) {
        fprintf(stderr, "handpose: cannot write to stdout: %s\n", strerror(errno));
        return -1;
    }
    return 0;
}

/* A device, pipe or socket: written in place, as a shell redirection would. */
static int write_special(const char *path, const char *data, size_t len) {
    int fd = open(path, O_WRONLY | O_TRUNC | O_CLOEXEC);
    int ok = fd >= 0 && !write_all(fd, data, len);
    int saved = errno;
    if (fd >= 0 && close(fd)) ok = 0, saved = errno;
    if (!ok) fprintf(stderr, "handpose: cannot write '%s': %s\n", path, strerror(saved));
    return ok ? 0 : -1;
}

/* Whether directory `dir` resolves to the same place as `canon` (realpath), e.g. "/dev/." and
 * "/dev", or "/proc/1234/fd" and "/proc/self/fd" in process 1234. */
static int same_dir(const char *dir, const char *canon) {
    char *a = realpath(dir, NULL), *b = realpath(canon, NULL);
    int same = a && b && !strcmp(a, b);
    free(a);
    free(b);
    return same;
}

/* The descriptor a path names directly, or -1: these are links whose target cannot be renamed
 * over (pipe:[N]) or must not be (a shell's >> redirection). Its directory is compared as
 * resolved, so "/dev/./stdout", "//dev/stdout" and /proc/PID/fd/N of this process count too; the
 * name itself is not resolved (that would give the file the descriptor has open). */
static int named_fd(const char *path) {
    const char *slash = strrchr(path, '/');
    const char *base = slash ? slash + 1 : path; /* a bare name is in "." ("1" in /dev/fd) */
    if (!*base) return -1;
    char dir[PATH_MAX] = ".";
    if (slash) {
        size_t dl = slash == path ? 1 : (size_t)(slash - path);
        if (dl >= sizeof dir) return -1;
        memcpy(dir, path, dl);
        dir[dl] = 0;
    }
    if (strspn(base, "0123456789") == strlen(base) && strlen(base) <= 6)
        return same_dir(dir, "/proc/self/fd") ? atoi(base) : -1;
    if (strcmp(base, "stdout") && strcmp(base, "stderr")) return -1;
    if (!same_dir(dir, "/dev")) return -1;
    return base[3] == 'o' ? 1 : 2;
}

static mode_t default_mode(void) {
    mode_t m = umask(0); /* the only way to read it; the subcommands are single-threaded here */
    umask(m);
    return 0666 & ~m;
}

/* A temporary file beside `target`, returned open with its name in tmp (malloc'd). */
static int make_temp(const char *target, char **tmp) {
    const char *slash = strrchr(target, '/');
    size_t dlen = slash ? (size_t)(slash - target) + 1 : 0;
    *tmp = malloc(dlen + sizeof ".handpose-XXXXXX");
    if (!*tmp) {
        errno = ENOMEM;
        return -1;
    }
    memcpy(*tmp, target, dlen);
    memcpy(*tmp + dlen, ".handpose-XXXXXX", sizeof ".handpose-XXXXXX");
    int fd = mkostemp(*tmp, O_CLOEXEC);
    if (fd < 0) {
        int saved = errno;
        free(*tmp);
        *tmp = NULL;
        errno = saved;
    }
    return fd;
}

int hp_cli_write_file(const char *path, const char *data, size_t len) {
    return hp_cli_write_file_if(path, data, len, NULL, NULL);
}

/* The caller's commit with SIGPIPE held back: a reader gone from its pipe would otherwise kill
 * the process with the temporary file still beside the target. The write fails with EPIPE
 * instead, and the signal it raised is taken off the pending set. */
static int run_commit(int (*commit)(void *), void *ctx) {
    sigset_t pipe_set, old;
    sigemptyset(&pipe_set);
    sigaddset(&pipe_set, SIGPIPE);
    pthread_sigmask(SIG_BLOCK, &pipe_set, &old);
    int rc = commit(ctx);
    const struct timespec now = {0, 0};
    while (sigtimedwait(&pipe_set, NULL, &now) == SIGPIPE) {
    }
    pthread_sigmask(SIG_SETMASK, &old, NULL);
    return rc;
}

int hp_cli_write_file_if(const char *path, const char *data, size_t len, int (*commit)(void *),
                         void *ctx) {
    int nfd = !strcmp(path, "-") ? 1 : named_fd(path);
    if (nfd >= 0 && commit && run_commit(commit, ctx)) return -1; /* in place: nothing to undo */
    if (nfd == 1) return write_stdout(data, len);
    if (nfd >= 0) {
        if (write_all(nfd, data, len)) {
            fprintf(stderr, "handpose: cannot write '%s': %s\n", path, strerror(errno));
            return -1;
        }
        return 0;
    }
    char *real = NULL, *tmp = NULL;
    const char *target = path;
    struct stat st;
    int exists = 0, fd = -1, ok = 0, saved = 0;
    if (!stat(path, &st)) { /* follows links: what is at the end decides */
        if (S_ISDIR(st.st_mode)) {
            errno = EISDIR;
            goto done;
        }
        if (!S_ISREG(st.st_mode))
            return commit && run_commit(commit, ctx) ? -1 : write_special(path, data, len);
        exists = 1;
    } else if (errno != ENOENT) {
        goto done;
    }
    if (!lstat(path, &st) && S_ISLNK(st.st_mode)) {
        /* the file it names is replaced; a dangling link names none, and is refused */
        if (!(real = realpath(path, NULL))) goto done;
        target = real;
        if (stat(target, &st)) goto done;
    }
    if ((fd = make_temp(target, &tmp)) < 0) goto done;
    if (write_all(fd, data, len) || fsync(fd) ||
        fchmod(fd, exists ? st.st_mode & 0777 : default_mode()))
        goto done;
    int c = close(fd);
    fd = -1;
    if (c) goto done;
    if (commit && run_commit(commit, ctx)) { /* the caller's say: the target stays as it was */
        unlink(tmp);
        free(tmp);
        free(real);
        return -1;
    }
    if (rename(tmp, target)) goto done;
    free(tmp), tmp = NULL;
    ok = 1;
done:
    saved = errno;
    if (fd >= 0) close(fd);
    if (tmp) unlink(tmp);
    if (!ok) fprintf(stderr, "handpose: cannot write '%s': %s\n", path, strerror(saved));
    free(tmp);
    free(real);
    return ok ? 0 : -1;
}

int hp_cli_same_file(const char *a, const char *b) {
    struct stat sa, sb;
    if (!a || !b || !strcmp(a, "-") || !strcmp(b, "-") || stat(a, &sa) || stat(b, &sb)) return 0;
    return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

char *hp_cli_read_file(const char *path, size_t max, const char *what, size_t *len, char *err,
                       size_t errlen) {
    FILE *f = strcmp(path, "-") ? fopen(path, "rb") : stdin;
    struct stat st;
    if (f && f != stdin && !fstat(fileno(f), &st) && S_ISDIR(st.st_mode)) {
        fclose(f);
        f = NULL;
        errno = EISDIR; /* fopen opens a directory for reading; only the read fails */
    }
    if (!f) {
        snprintf(err, errlen, "%s", strerror(errno));
        return NULL;
    }
    size_t cap = 1 << 16, n = 0;
    char *buf = malloc(cap);
    snprintf(err, errlen, "out of memory");
    while (buf) {
        size_t got = fread(buf + n, 1, cap - n, f);
        n += got;
        if (n < cap) break;
        char *nb = NULL;
        if (cap >= max && fgetc(f) == EOF && !ferror(f)) break; /* exactly the limit */
        if (cap >= max) /* an endless stream (/dev/zero) ends here, not in the OOM killer */
            snprintf(err, errlen, "larger than the %zu MiB %s may have", max >> 20, what);
        else
            nb = realloc(buf, cap *= 2);
        if (!nb) free(buf);
        buf = nb;
    }
    if (buf && ferror(f)) {
        snprintf(err, errlen, "read error: %s", strerror(errno));
        free(buf), buf = NULL;
    }
    if (f != stdin) fclose(f);
    *len = n;
    return buf;
}
