/*
 * cli.h - the handpose command line: one function per subcommand. Each returns the process exit
 * code (0 success, 1 failure, 2 invalid input) and prints its own messages to stderr. The
 * helpers below (cli.c: options; cli_file.c: files) print theirs there too.
 */
#ifndef HP_CLI_H
#define HP_CLI_H

#include <stddef.h>
#include <stdint.h>

int hp_cmd_render(int argc, char **argv);
int hp_cmd_mesh(int argc, char **argv);
int hp_cmd_serve(int argc, char **argv);
int hp_cmd_estimate(int argc, char **argv);
int hp_cmd_synth(int argc, char **argv);
int hp_cmd_healthcheck(int argc, char **argv);
int hp_cmd_bench(int argc, char **argv);

/* Writes `len` bytes to `path` ("-" = stdout): a regular file (or one a symbolic link names) is
 * replaced through a temporary file in its directory, renamed into place with the old file's
 * permission bits, so a failed run never leaves a partial file; a device, a pipe and a
 * descriptor named as a file (/dev/stdout, /dev/fd/N) are written in place (cli_file.c). 0 or
 * -1 with a message on stderr. */
int hp_cli_write_file(const char *path, const char *data, size_t len);

/* As hp_cli_write_file, but commit(ctx) runs once the data is safe in the temporary file, just
 * before the rename (first, for a target written in place), with SIGPIPE held back; when it
 * fails (non-zero) the target is left as it was and the result is -1 (commit prints its own
 * message). A rename that fails after a commit that succeeded is -1 too: what commit did (the
 * truth printed) stands, the old file too. */
int hp_cli_write_file_if(const char *path, const char *data, size_t len, int (*commit)(void *),
                         void *ctx);

/* 1 when both paths name one existing file (an output that would overwrite an input). */
int hp_cli_same_file(const char *a, const char *b);

/* The whole file at `path` ("-" = stdin), malloc'd, at most `max` bytes (a power of two times
 * 64 KiB); NULL with a message in err ("larger than the N MiB WHAT may have" past the limit). */
char *hp_cli_read_file(const char *path, size_t max, const char *what, size_t *len, char *err,
                       size_t errlen);

/* One option of a subcommand: `value` receives its argument, or `flag` is set to 1 for an option
 * that takes none. */
typedef struct hp_cli_opt {
    const char *name, *alias; /* alias may be NULL */
    const char **value;
    int *flag;
} hp_cli_opt;

/* Reads argv[1 .. argc) into opts (at most 64): each option at most once and with its value; a
 * word that is no option goes to *positional when that is given and still NULL. 0 to go on, 1
 * after printing usage to stdout for -h or --help (exit 0), 2 after "handpose CMD: unexpected
 * argument 'X'" (or "option 'X' given twice", "option 'X' wants a value") and the usage on
 * stderr. */
int hp_cli_parse(const char *cmd, int argc, char **argv, const hp_cli_opt *opts, size_t nopts,
                 const char *usage, const char **positional);

/* Option values (cli.c): a whole decimal number in lo..hi, digits only (no blank, no sign), no
 * trailing characters, no overflow. 0, or -1 after printing "handpose CMD: NAME wants an integer in
 * LO..HI" to stderr
 * (*out untouched). */
int hp_cli_uint(const char *cmd, const char *name, const char *v, uint64_t lo, uint64_t hi,
                uint64_t *out);

#endif
