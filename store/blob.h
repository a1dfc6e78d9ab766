/*
 * blob.h - the compact on-disk codec for one renderer component (hp_component).
 *
 * Format (all integers LEB128 varints; "s" = zig-zag signed):
 *   u8 version (1), flags, ncurves, nverts, nfolds
 *   per curve: flags, s above, s below, count, then `count` vertices as s dx, s dy, s dz from the
 *     previous vertex of the curve; the first vertex of a curve is relative to the previous
 *     curve's first vertex (the first curve's to (0,0,0))
 *   per fold: s (curve - previous fold's curve), vertex, s cover_before, s cover_after
 *   CRC-32 (IEEE, little-endian) of everything before it.
 * The component name is not stored (the database key gives it); bbox is recomputed on decode.
 * Curves' `first` and `fold_first`/`fold_count` must be canonical (vertices and folds stored in
 * curve order, as hp_builder_finish produces); encode refuses anything else.
 *
 * Ownership: store_blob_encode hands the caller a malloc'd buffer (free()); store_blob_decode
 * hands over one allocation (header, curves, vertices, folds, name) freed by hp_component_free.
 *
 * Errors: 0 or a negative STORE_E* code with a one-line message in (err, errlen) (err may be
 * NULL). The decoder bounds-checks every read and is safe on arbitrary bytes.
 */
#ifndef STORE_BLOB_H
#define STORE_BLOB_H

#include <stddef.h>
#include <stdint.h>

#include "hp_render.h"

enum {
    STORE_OK = 0,
    STORE_EINVAL = -1,    /* bad argument or non-canonical component */
    STORE_ENOMEM = -2,    /* allocation failed */
    STORE_ECORRUPT = -3,  /* blob or database damaged */
    STORE_EIO = -4,       /* file system or SQLite failure */
    STORE_EFORMAT = -5,   /* not a handpose database, or another format version */
    STORE_ENOTFOUND = -6, /* no such entry (or the entry failed to preprocess at build) */
    STORE_EBUSY = -7      /* another build of the same database is running */
};

#define STORE_BLOB_VERSION 1
/* The largest blob encoded or decoded: 13 times the hand's largest (1,243 bytes). Beyond it a
 * crafted blob with a valid checksum could make the checked decode (its presplit test pairs
 * segments) and a render (crossings of one component with itself) quadratic in its size. */
#define STORE_BLOB_MAX (16u << 10)

/* CRC-32 (IEEE 802.3, reflected, as zlib's crc32) of n bytes, continuing from `crc` (start 0). */
uint32_t store_crc32(uint32_t crc, const void *data, size_t n);

/* Encodes c into a new buffer (*out, *len). 0, STORE_EINVAL (NULL or non-canonical component, or
 * a blob beyond STORE_BLOB_MAX; no message: the code says it all) or STORE_ENOMEM. */
int store_blob_encode(const hp_component *c, uint8_t **out, size_t *len);

/* Decodes a blob; `name` (NULL = "") is copied into the component. A blob beyond STORE_BLOB_MAX,
 * or of another blob version (the file's format version is current, so that is damage), is
 * STORE_ECORRUPT. Only the bytes are checked:
 * its flags (HP_COMP_PRESPLIT, which the sweep trusts) and geometry are as stored. */
int store_blob_decode(const uint8_t *data, size_t len, const char *name, hp_component **out,
                      char *err, size_t errlen);

/* store_blob_decode, then the renderer's validator on the component alone (surfaces
 * 0 .. nsurfaces-1): STORE_ECORRUPT with the validator's message if it fails. What it hands out
 * may be rendered with HP_RENDER_NO_VALIDATE, as the store's readers do. */
int store_blob_decode_checked(const uint8_t *data, size_t len, const char *name, uint32_t nsurfaces,
                              hp_component **out, char *err, size_t errlen);

/* 1 if a and b have equal counts, flags, bbox, curves, vertices and folds (names ignored). */
int store_component_equal(const hp_component *a, const hp_component *b);

#endif
