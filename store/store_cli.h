/*
 * store_cli.h - the database subcommands of the handpose command line (server/cmd_store.c).
 * Each returns the process exit code (0 success, 1 failure, 2 bad usage) and prints its own
 * messages to stderr; results go to stdout.
 *
 *   handpose build [--out hand.db] [--views N] [--jobs N]
 *   handpose stats [--db hand.db]
 */
#ifndef STORE_CLI_H
#define STORE_CLI_H

int hp_cmd_build(int argc, char **argv);
int hp_cmd_stats(int argc, char **argv);

#endif
