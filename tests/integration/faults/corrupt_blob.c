/*
 * corrupt_blob.c DB VIEW PART SETTING [delete] - flips one bit in the middle of a component blob
 * in place (the database fault the service must survive: that entry's checksum fails), or with
 * `delete` removes the entry without recording it as not preprocessed (a damaged database).
 */
#include <sqlite3.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int main(int argc, char **argv) {
    sqlite3 *db = NULL;
    sqlite3_stmt *q = NULL;
    int rc = 1;
    if (argc != 5 && !(argc == 6 && !strcmp(argv[5], "delete"))) {
        fprintf(stderr, "usage: corrupt_blob DB VIEW PART SETTING [delete]\n");
        return 2;
    }
    int key[3] = {atoi(argv[2]), atoi(argv[3]), atoi(argv[4])};
    if (argc == 6) {
        char sql[160];
        snprintf(sql, sizeof sql, "DELETE FROM components WHERE view=%d AND part=%d AND setting=%d",
                 key[0], key[1], key[2]);
        rc = sqlite3_open(argv[1], &db) != SQLITE_OK ||
             sqlite3_exec(db, sql, NULL, NULL, NULL) != SQLITE_OK || sqlite3_changes(db) != 1;
        goto done;
    }
    if (sqlite3_open(argv[1], &db) != SQLITE_OK ||
        sqlite3_prepare_v2(db, "SELECT blob FROM components WHERE view=? AND part=? AND setting=?",
                           -1, &q, NULL) != SQLITE_OK)
        goto done;
    for (int i = 0; i < 3; i++) sqlite3_bind_int(q, i + 1, key[i]);
    if (sqlite3_step(q) != SQLITE_ROW) goto done;
    int len = sqlite3_column_bytes(q, 0);
    unsigned char *b = malloc(len > 0 ? (size_t)len : 1);
    if (!b) goto done;
    memcpy(b, sqlite3_column_blob(q, 0), (size_t)len);
    sqlite3_finalize(q);
    b[len / 2] ^= 0x10;
    if (sqlite3_prepare_v2(db, "UPDATE components SET blob=? WHERE view=? AND part=? AND setting=?",
                           -1, &q, NULL) != SQLITE_OK) {
        free(b);
        q = NULL;
        goto done;
    }
    sqlite3_bind_blob(q, 1, b, len, free);
    for (int i = 0; i < 3; i++) sqlite3_bind_int(q, i + 2, key[i]);
    rc = sqlite3_step(q) == SQLITE_DONE ? 0 : 1;
done:
    if (rc) fprintf(stderr, "corrupt_blob: %s\n", db ? sqlite3_errmsg(db) : "cannot open");
    sqlite3_finalize(q);
    sqlite3_close(db);
    return rc;
}
