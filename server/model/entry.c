/* entry.c - component entries of the hand (see hp_entry.h). */
#include "hp_entry.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int hp_hand_meshes_build(hp_hand_meshes *hm, const hp_hand_tess *tess, char *err, size_t errlen) {
    memset(hm, 0, sizeof *hm);
    for (int p = 0; p < HP_NPARTS; p++)
        for (int s = 0; s < hp_hand_nsettings(p); s++) {
            int rc = hp_hand_part_mesh(p, s, tess, &hm->pm[p][s], err, errlen);
            if (!rc) rc = hp_pre_topo_build(&hm->pm[p][s].mesh, &hm->topo[p][s], err, errlen);
            if (rc) {
                hp_hand_meshes_free(hm);
                return rc;
            }
        }
    return 0;
}

void hp_hand_meshes_free(hp_hand_meshes *hm) {
    if (!hm) return;
    for (int p = 0; p < HP_NPARTS; p++)
        for (int s = 0; s < HP_HAND_MAX_SETTINGS; s++) {
            hp_part_mesh_free(&hm->pm[p][s]);
            hp_pre_topo_free(&hm->topo[p][s]);
        }
}

static hp_pre_input part_input(const hp_hand_meshes *hm, const double *rot, int part, int setting) {
    const hp_part_mesh *pm = &hm->pm[part][setting];
    hp_pre_input in;
    memset(&in, 0, sizeof in);
    in.mesh = &pm->mesh;
    in.topo = &hm->topo[part][setting];
    in.rot = rot;
    in.surface = part;
    in.name = hp_hand_part_name(part);
    in.core = pm->core;
    in.ncore = pm->ncore;
    in.core_parent = pm->core_parent;
    in.vertex_core = pm->vertex_core;
    in.simplify_tol = HP_PRE_SIMPLIFY_TOL;
    return in;
}

int hp_entry_palm(const hp_hand_meshes *hm, const double *rot, unsigned hubs, hp_component **out,
                  hp_pre_anchor **anchors, uint32_t *nanchors, char *err, size_t errlen) {
    hp_pre_input in = part_input(hm, rot, HP_PART_PALM, 0);
    uint32_t core[HP_NPARTS];
    for (int f = 1; f < HP_NPARTS; f++)
        if (hubs & (1u << f)) core[in.nextra++] = hm->pm[HP_PART_PALM][0].hub[f];
    in.extra_core = core;
    return hp_preprocess(&in, out, anchors, nanchors, NULL, err, errlen);
}

int hp_entry_finger(const hp_hand_meshes *hm, const double *rot, int part, int setting,
                    const hp_pre_anchor *anchors, uint32_t nanchors, hp_component **out, int *hub,
                    char *err, size_t errlen) {
    const hp_part_mesh *palm = &hm->pm[HP_PART_PALM][0];
    hp_pre_input in = part_input(hm, rot, part, setting);
    in.anchors = anchors;
    in.nanchors = nanchors;
    in.anchor_mesh = &palm->mesh;
    /* the palm's core points, this finger's hub first: any of them joins the palm's QI */
    double targets[3 * HP_NPARTS];
    int target_part[HP_NPARTS];
    uint32_t nt = 0;
    target_part[nt++] = part;
    for (int f = 1; f < HP_NPARTS; f++)
        if (f != part) target_part[nt++] = f;
    for (uint32_t i = 0; i < nt; i++)
        memcpy(&targets[3 * i], &palm->core[3 * palm->hub[target_part[i]]], 3 * sizeof(double));
    in.anchor_hubs = targets;
    in.nanchor_hubs = nt;
    /* entries combine freely: the link must miss every setting of every other finger */
    const hp_mesh *obst[HP_NPARTS * HP_HAND_MAX_SETTINGS];
    uint32_t n = 0;
    for (int o = 1; o < HP_NPARTS; o++)
        for (int t = 0; o != part && t < hp_hand_nsettings(o); t++) obst[n++] = &hm->pm[o][t].mesh;
    in.obstacles = obst;
    in.nobstacles = n;
    hp_pre_stats st;
    int rc = hp_preprocess(&in, out, NULL, NULL, &st, err, errlen);
    if (hub) *hub = !rc && st.through_hub >= 0 ? target_part[st.through_hub] : -1;
    return rc;
}

static int note_missing(hp_entry_view *v, int part, int setting, const char *why) {
    return (v->missing[part][setting] = strdup(why)) ? 0 : HP_ENOMEM;
}

/* The palm with only the hubs in `used`, if its anchors are those the fingers were linked to
 * (they should be: the boundary does not depend on the hubs); else the first palm stays. */
static int rebuild_palm(const hp_hand_meshes *hm, const double *rot, unsigned used,
                        hp_entry_view *v, const hp_pre_anchor *anchors, uint32_t nanch) {
    hp_component *c = NULL;
    hp_pre_anchor *a = NULL;
    uint32_t n = 0;
    char msg[256];
    int rc = hp_entry_palm(hm, rot, used, &c, &a, &n, msg, sizeof msg);
    if (rc == HP_ENOMEM) goto done;
    rc = 0;
    if (c && n == nanch && !memcmp(a, anchors, n * sizeof *a)) {
        hp_component_free(v->entry[HP_PART_PALM][0]);
        v->entry[HP_PART_PALM][0] = c;
        v->palm_hubs = used;
        c = NULL;
    }
done:
    hp_component_free(c);
    free(a);
    return rc;
}

int hp_entry_view_build(const hp_hand_meshes *hm, const double *rot, hp_entry_view *v, char *err,
                        size_t errlen) {
    memset(v, 0, sizeof *v);
    hp_pre_anchor *anchors = NULL;
    uint32_t nanch = 0;
    unsigned used = 0;
    char msg[512];
    int rc = hp_entry_palm(hm, rot, HP_ENTRY_ALL_HUBS, &v->entry[HP_PART_PALM][0], &anchors, &nanch,
                           msg, sizeof msg);
    if (rc && rc != HP_ENOMEM) rc = note_missing(v, HP_PART_PALM, 0, msg);
    v->palm_hubs = HP_ENTRY_ALL_HUBS;
    for (int p = 1; p < HP_NPARTS && rc != HP_ENOMEM; p++)
        for (int s = 0; s < hp_hand_nsettings(p) && rc != HP_ENOMEM; s++) {
            int hub;
            rc = hp_entry_finger(hm, rot, p, s, anchors, nanch, &v->entry[p][s], &hub, msg,
                                 sizeof msg);
            if (rc && rc != HP_ENOMEM) rc = note_missing(v, p, s, msg);
            v->hub[p][s] = (int8_t)hub;
            if (!rc && hub >= 0) used |= 1u << hub;
        }
    if (!rc && v->entry[HP_PART_PALM][0] && used != HP_ENTRY_ALL_HUBS)
        rc = rebuild_palm(hm, rot, used, v, anchors, nanch);
    free(anchors);
    if (rc) {
        hp_entry_view_free(v);
        snprintf(err, errlen, "out of memory");
    }
    return rc;
}

void hp_entry_view_free(hp_entry_view *v) {
    if (!v) return;
    for (int p = 0; p < HP_NPARTS; p++)
        for (int s = 0; s < HP_HAND_MAX_SETTINGS; s++) {
            hp_component_free(v->entry[p][s]);
            free(v->missing[p][s]);
            v->entry[p][s] = NULL;
            v->missing[p][s] = NULL;
        }
}
