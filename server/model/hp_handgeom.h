/*
 * hp_handgeom.h - internal to server/model: the two shape builders behind hp_hand_part_mesh
 * (the palm superellipsoid and the swept finger tube). Not part of the public API.
 *
 * Ownership and errors as in hp_hand.h: builders fill a caller-owned hp_part_mesh with new
 * arrays; 0, -1 (invalid spec) or -2 (out of memory) with a message.
 */
#ifndef HP_HANDGEOM_H
#define HP_HANDGEOM_H

#include "hp_hand.h"

/* Palm superellipsoid: centre, semi-axes (x, y, z half thickness), plan and profile exponents. */
#define HP_PALM_CX 0.0
#define HP_PALM_CY 49.0
#define HP_PALM_A 42.5
#define HP_PALM_B 49.0
#define HP_PALM_H 13.0
#define HP_PALM_P 3.0
#define HP_PALM_Q 2.6

/* Point of the palm surface at plan angle omega (0 = +x, pi/2 = +y) and elevation eta (+z up),
 * and its outward unit normal (normal may be NULL). */
void hp_palm_point(double omega, double eta, double p[3], double normal[3]);

/* Builds the palm; hub_toward[f] (f = 1..5) are the finger base cap centres the hubs aim at. */
int hp_palm_build(const hp_hand_tess *t, const double hub_toward[HP_NPARTS][3], hp_part_mesh *out,
                  char *err, size_t errlen);

typedef struct hp_tube_spec {
    double base[3];     /* base cap centre: the joint the whole finger rotates about */
    double dir[3];      /* unit heading of the first phalanx */
    double bend[3];     /* unit, orthogonal to dir: the side the joints bend toward */
    double len[3];      /* joint-to-joint lengths; the last ends at the tip cap centre */
    double bend_deg[2]; /* bends at the two inner joints (negative = hyperextension) */
    double radius[4];   /* tube radius at base, inner joint 1, inner joint 2, tip */
    double arc_margin;  /* arc radius at a joint = tube radius there + arc_margin */
} hp_tube_spec;

int hp_tube_build(const hp_tube_spec *s, const hp_hand_tess *t, hp_part_mesh *out, char *err,
                  size_t errlen);

#endif
