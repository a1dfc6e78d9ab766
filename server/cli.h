/*
 * cli.h - the handpose command line: one function per subcommand. Each returns the process exit
 * code (0 success, 1 failure, 2 invalid input) and prints its own messages to stderr.
 */
#ifndef HP_CLI_H
#define HP_CLI_H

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

#endif
