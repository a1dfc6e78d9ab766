/*
 * cli.h - the handpose command line: one function per subcommand. Each returns the process exit
 * code (0 success, 1 failure, 2 invalid input) and prints its own messages to stderr.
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

/* Writes `len` bytes to `path` through a temporary file renamed into place ("-" = stdout), so a
 * failed run never leaves a partial file. 0 or -1 with a message on stderr. */
int hp_cli_write_file(const char *path, const char *data, size_t len);

/* The whole file at `path` ("-" = stdin), malloc'd, at most `max` bytes (a power of two times
 * 64 KiB); NULL with a message in err ("larger than the N MiB WHAT may have" past the limit). */
char *hp_cli_read_file(const char *path, size_t max, const char *what, size_t *len, char *err,
                       size_t errlen);

/* Option values (cli.c): a whole decimal number in lo..hi, no sign, no trailing characters, no
 * overflow. 0, or -1 after printing "handpose CMD: NAME wants an integer in LO..HI" to stderr
 * (*out untouched). */
int hp_cli_uint(const char *cmd, const char *name, const char *v, uint64_t lo, uint64_t hi,
                uint64_t *out);

#endif
