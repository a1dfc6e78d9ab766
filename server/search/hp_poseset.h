/*
 * hp_poseset.h - the searchable poses: every view of the database times every valid finger
 * combination, and the decoded components they are rendered from.
 *
 * A pose id is view * HP_POSE_NCODES + code, where the finger code is the mixed-radix number
 * of (thumb, index, middle, ring, pinky) settings, thumb most significant: ids are stable
 * whatever subset an index covers. A poseset holds the valid codes in increasing order.
 *
 * A hp_complib holds every component of the views it was loaded for, decoded once, immutable
 * afterwards: threads render from it without locks, each with its own hp_renderer.
 *
 * Ownership: hp_poseset_free / hp_complib_free release everything (NULL-safe).
 * Errors: 0 or a negative STORE_E* code with a message in (err, errlen).
 */
#ifndef HP_POSESET_H
#define HP_POSESET_H

#include <stdint.h>

#include "hp_feature.h"
#include "hp_hand.h"
#include "hp_pose.h"
#include "hp_render.h"
#include "store.h"

#define HP_POSE_NCODES 40824u /* 7 * 9 * 8 * 9 * 9 */

typedef struct hp_poseset {
    int nviews;      /* views of the database */
    uint32_t ncodes; /* valid finger combinations */
    uint32_t *codes; /* increasing */
    uint8_t *valid;  /* HP_POSE_NCODES flags */
} hp_poseset;

int hp_poseset_load(store *st, hp_poseset *ps, char *err, size_t errlen);
void hp_poseset_free(hp_poseset *ps);

uint32_t hp_pose_code(const int setting[HP_NPARTS]);
void hp_pose_of_code(uint32_t code, int setting[HP_NPARTS]); /* setting[0] = 0 */
static inline uint32_t hp_pose_id(int view, uint32_t code) {
    return (uint32_t)view * HP_POSE_NCODES + code;
}
void hp_pose_of_id(uint32_t id, hp_pose *pose); /* roll 0 */

typedef struct hp_complib hp_complib;

/* Decodes every component of views [0, nviews) (nviews <= the database's). An entry whose blob
 * fails its checksum, or that the build recorded as not preprocessed, is left out and counted:
 * rendering a pose that needs it fails with STORE_ECORRUPT (the message says which), every
 * other pose renders. */
int hp_complib_load(store *st, int nviews, hp_complib **out, char *err, size_t errlen);
void hp_complib_free(hp_complib *lib);
/* Entries left out as damaged or missing, and the first one's message (NULL when none). */
uint32_t hp_complib_broken(const hp_complib *lib, const char **first);
int hp_complib_nviews(const hp_complib *lib);
const hp_component *hp_complib_get(const hp_complib *lib, int view, int part, int setting);

/*
 * Renders the parts in `mask` of the pose (view, settings; roll ignored) with renderer r, its
 * polygons and its labelled boundary (HP_RENDER_BOUNDARY, from which hp_feature_from_result
 * takes the feature); the result lives until r's next render. 0 or a negative code.
 */
int hp_complib_render(const hp_complib *lib, hp_renderer *r, const hp_pose *pose, unsigned mask,
                      hp_result *res, char *err, size_t errlen);

/* Renders pose `id` (all parts), its visible boundary only, and computes its feature (frame
 * may be NULL): the same feature as from hp_complib_render's result. */
int hp_complib_feature(const hp_complib *lib, hp_renderer *r, uint32_t id, hp_feature *f,
                       hp_feature_frame *frame, char *err, size_t errlen);

#endif
