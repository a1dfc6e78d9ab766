/* entry.c - component entries of the hand (see hp_entry.h). */
#include "hp_entry.h"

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

int hp_entry_palm(const hp_hand_meshes *hm, const double *rot, hp_component **out,
                  hp_pre_anchor **anchors, uint32_t *nanchors, char *err, size_t errlen) {
    hp_pre_input in = part_input(hm, rot, HP_PART_PALM, 0);
    uint32_t hubs[HP_NPARTS];
    for (int f = 1; f < HP_NPARTS; f++) hubs[f - 1] = hm->pm[HP_PART_PALM][0].hub[f];
    in.extra_core = hubs;
    in.nextra = HP_NPARTS - 1;
    return hp_preprocess(&in, out, anchors, nanchors, NULL, err, errlen);
}

int hp_entry_finger(const hp_hand_meshes *hm, const double *rot, int part, int setting,
                    const hp_pre_anchor *anchors, uint32_t nanchors, hp_component **out, char *err,
                    size_t errlen) {
    const hp_part_mesh *palm = &hm->pm[HP_PART_PALM][0];
    hp_pre_input in = part_input(hm, rot, part, setting);
    in.anchors = anchors;
    in.nanchors = nanchors;
    in.anchor_mesh = &palm->mesh;
    /* the palm's core points, this finger's hub first: any of them joins the palm's QI */
    double targets[3 * HP_NPARTS];
    uint32_t nt = 0;
    memcpy(&targets[3 * nt++], &palm->core[3 * palm->hub[part]], 3 * sizeof(double));
    for (int f = 1; f < HP_NPARTS; f++)
        if (f != part)
            memcpy(&targets[3 * nt++], &palm->core[3 * palm->hub[f]], 3 * sizeof(double));
    in.anchor_hubs = targets;
    in.nanchor_hubs = nt;
    /* entries combine freely: the link must miss every setting of every other finger */
    const hp_mesh *obst[HP_NPARTS * HP_HAND_MAX_SETTINGS];
    uint32_t n = 0;
    for (int o = 1; o < HP_NPARTS; o++)
        for (int t = 0; o != part && t < hp_hand_nsettings(o); t++) obst[n++] = &hm->pm[o][t].mesh;
    in.obstacles = obst;
    in.nobstacles = n;
    return hp_preprocess(&in, out, NULL, NULL, NULL, err, errlen);
}
