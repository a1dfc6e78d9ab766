/*
 * hp_entry.h - one component entry of the database: a part in one view and setting,
 * preprocessed with everything it needs from the rest of the hand (the palm's hubs and boundary
 * for a finger's link, every setting of the other fingers as obstacles the link must avoid).
 *
 * Ownership: an hp_hand_meshes owns the posed meshes of every part and setting and their
 * topologies (hp_hand_meshes_free; NULL-safe). Entries are new components the caller frees with
 * hp_component_free; palm anchors are malloc'd and freed with free(). An hp_entry_view owns its
 * entries and messages (hp_entry_view_free).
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

/* A hub mask has bit (1 << part) for each finger whose hub the palm joins to its core; this one
 * has every finger's. */
#define HP_ENTRY_ALL_HUBS (((1u << HP_NPARTS) - 1) & ~(1u << HP_PART_PALM))

/* The palm in the view with rotation `rot`, with auxiliary paths to the hubs in `hubs` (a link
 * through both solids ends at one), and its boundary vertices for the fingers' links. The
 * boundary, so the anchors, do not depend on `hubs`. */
int hp_entry_palm(const hp_hand_meshes *hm, const double *rot, unsigned hubs, hp_component **out,
                  hp_pre_anchor **anchors, uint32_t *nanchors, char *err, size_t errlen);

/* A finger (thumb included) in a setting, linked to the palm of the same view; *hub (may be
 * NULL) is the part whose palm hub its link through both solids ends at, or -1 (a link through
 * free space). Such a finger needs a palm built with that hub. */
int hp_entry_finger(const hp_hand_meshes *hm, const double *rot, int part, int setting,
                    const hp_pre_anchor *anchors, uint32_t nanchors, hp_component **out, int *hub,
                    char *err, size_t errlen);

/* Every entry of one view. entry[part][setting] is NULL where it cannot be built, with the
 * reason in missing[part][setting] (malloc'd; else NULL). */
typedef struct hp_entry_view {
    hp_component *entry[HP_NPARTS][HP_HAND_MAX_SETTINGS];
    char *missing[HP_NPARTS][HP_HAND_MAX_SETTINGS];
    int8_t hub[HP_NPARTS][HP_HAND_MAX_SETTINGS]; /* each finger entry's hub (hp_entry_finger) */
    unsigned palm_hubs; /* the hubs the palm entry joins (a mask as for hp_entry_palm) */
} hp_entry_view;

/* Builds a view's palm, then every finger setting linked to it, then the palm once more with
 * only the hubs those links use (the fingers' links through the palm's inside are rare: most
 * views need none, and each hub path crosses the fingers drawn over the palm in every pose).
 * Returns 0 or HP_ENOMEM; entries that cannot be built are listed as missing. Free with
 * hp_entry_view_free (NULL-safe); *out is cleared first. */
int hp_entry_view_build(const hp_hand_meshes *hm, const double *rot, hp_entry_view *out, char *err,
                        size_t errlen);
void hp_entry_view_free(hp_entry_view *v);

#endif
