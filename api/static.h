/*
 * static.h - serves files below one web directory: GET <prefix> gives index.html, GET
 * <prefix>a/b.css gives <root>/a/b.css with its content type. Paths with "..", ".", empty
 * segments, backslashes, control bytes, '%' left after decoding or an encoded NUL are refused
 * (400); hidden files (".name"), missing files and files whose real path (symlinks resolved)
 * lies outside the root are 404, and so is anything but a regular file (a FIFO is never opened
 * for long); "<prefix>dir" is a 301 to "<prefix>dir/". Files carry a weak ETag (inode, size,
 * modification time) and an If-None-Match naming it is answered 304. All errors are JSON.
 *
 * Ownership: hp_static_new copies the directory (resolved with realpath) and prefix; the caller
 * frees the hp_static after the server that uses it.
 * Errors: hp_static_new returns NULL with a message in err.
 */
#ifndef HP_STATIC_H
#define HP_STATIC_H

#include <stddef.h>

#include "http.h"

typedef struct hp_static hp_static;

/* url_prefix must start and end with '/' ("/", "/static/"); NULL = "/". Mount the handler with
 * a route {"GET", "<prefix>*", hp_static_handler, st}. */
hp_static *hp_static_new(const char *dir, const char *url_prefix, char *err, size_t errlen);
void hp_static_free(hp_static *st);

int hp_static_handler(const hp_http_request *req, hp_http_response *resp, void *user);

/* Content type for a file name by its extension; application/octet-stream if unknown. */
const char *hp_static_content_type(const char *name);

#endif
