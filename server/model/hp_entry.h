/*
 * hp_entry.h - one component entry of the database: a part in one view and setting,
 * preprocessed with everything it needs from the rest of the hand (the palm's hubs and boundary
 * for a finger's link, every setting of the other fingers as obstacles the link must avoid).
 *
 * Ownership: an hp_hand_meshes owns the posed meshes of every part and setting and their
 * topologies (hp_hand_meshes_free; NULL-safe). Entries are new components the caller frees with
 * hp_component_free; palm anchors are malloc'd and freed with free().
 *
 * Errors: 0 or a negative code with a message in the caller's buffer.
 */
#ifndef HP_ENTRY_H
#define HP_ENTRY_H

#include "hp_hand.h"
#include "hp_preprocess.h"

typedef struct hp_hand_meshes {
    hp_part_mesh pm[HP_NPARTS][HP_HAND_MAX_SETTINGS];
    hp_pre_topo topo[HP_NPARTS][HP_HAND_MAX_SETTINGS];
} hp_hand_meshes;

/* Builds every part in every setting (tess NULL = default). */
int hp_hand_meshes_build(hp_hand_meshes *hm, const hp_hand_tess *tess, char *err, size_t errlen);
void hp_hand_meshes_free(hp_hand_meshes *hm);

/* The palm in the view with rotation `rot`, and its boundary vertices for the fingers' links. */
int hp_entry_palm(const hp_hand_meshes *hm, const double *rot, hp_component **out,
                  hp_pre_anchor **anchors, uint32_t *nanchors, char *err, size_t errlen);

/* A finger (thumb included) in a setting, linked to the palm of the same view. */
int hp_entry_finger(const hp_hand_meshes *hm, const double *rot, int part, int setting,
                    const hp_pre_anchor *anchors, uint32_t nanchors, hp_component **out, char *err,
                    size_t errlen);

#endif
