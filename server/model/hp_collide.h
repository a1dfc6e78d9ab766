/*
 * hp_collide.h - which finger settings cannot occur together (paper, section III: impossible
 * combinations are found during preprocessing and left out of the index, so the renderer never
 * meets intersecting surfaces).
 *
 * Two posed parts are incompatible when any triangle of one intersects, or comes within
 * HP_COLLIDE_CLEARANCE_MM of, a triangle of the other. The test is conservative: distances are
 * computed in double precision and anything at or under the clearance counts as contact.
 *
 * Ownership: hp_collide_table fills a caller-owned hp_collide_result whose matrices are
 * allocated; hp_collide_result_free releases them (NULL-safe, zeroes the struct).
 *
 * Errors: 0, -1 (bad argument), -2 (out of memory) or -3 (the geometry breaks its own promise:
 * a finger touches the palm or a mesh is invalid), with a message in (err, errlen).
 */
#ifndef HP_COLLIDE_H
#define HP_COLLIDE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "hp_aabb.h"
#include "hp_hand.h"
#include "hp_mesh.h"

#define HP_COLLIDE_CLEARANCE_MM 0.25
/* 7 * 9 * 8 * 9 * 9 combinations of the five fingers' settings. */
#define HP_COLLIDE_NCOMBINATIONS 40824u

typedef struct hp_collide_result {
    int nsettings[HP_NPARTS];
    /* For fingers 1 <= a < b <= 5: incompatible[a][b][ia * nsettings[b] + ib] is true when
     * setting ia of a and ib of b touch. Every finger pair is tested (neighbours and the thumb
     * against every finger); entries for a >= b or the palm are NULL. */
    bool *incompatible[HP_NPARTS][HP_NPARTS];
    uint32_t nincompatible[HP_NPARTS][HP_NPARTS];
    /* Smallest finger-to-palm triangle distance over all settings (mm, capped at 10). */
    double palm_clearance;
    int palm_clearance_part, palm_clearance_setting;
} hp_collide_result;

/*
 * 1 if some triangle pair of a and b is within `clearance` (witness triangles in *wa, *wb when
 * not NULL), else 0. The trees must have been built from the same meshes.
 */
int hp_collide_meshes(const hp_mesh *a, const hp_aabb *ta, const hp_mesh *b, const hp_aabb *tb,
                      double clearance, uint32_t *wa, uint32_t *wb);

/* Smallest triangle-to-triangle distance between a and b, or `cap` if none is below it. */
double hp_collide_distance(const hp_mesh *a, const hp_aabb *ta, const hp_mesh *b, const hp_aabb *tb,
                           double cap);

/*
 * Builds every part in every setting (tess NULL = default), checks each mesh (hp_mesh_validate)
 * and every finger setting against the palm, then fills the incompatibility matrices.
 */
int hp_collide_table(const hp_hand_tess *tess, hp_collide_result *out, char *err, size_t errlen);

void hp_collide_result_free(hp_collide_result *r);

/* Number of the 40824 finger combinations with no incompatible pair. */
uint32_t hp_collide_count_valid(const hp_collide_result *r);

/*
 * 1 if the combination (setting[1..5]; setting[0], the palm, is ignored) has no incompatible
 * pair; 0 if it is impossible, with the colliding fingers named in why ("index-middle,
 * ring-pinky"); -1 for a setting out of range.
 */
int hp_collide_combination_ok(const hp_collide_result *r, const int setting[HP_NPARTS], char *why,
                              size_t whylen);

#endif
