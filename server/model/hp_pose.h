/*
 * hp_pose.h - a pose: a view, an in-plane roll and one setting per finger, written
 * "view=V,roll=R,thumb=T,index=I,middle=M,ring=G,pinky=P" (0-based indices; roll in degrees,
 * default 0, turning the rendered image counter-clockwise about the view axis).
 *
 * Errors: hp_pose_parse returns 0, or -1 with a message naming the field and its allowed range.
 */
#ifndef HP_POSE_H
#define HP_POSE_H

#include <stddef.h>

#include "hp_hand.h"

typedef struct hp_pose {
    int view;
    double roll_deg;
    int setting[HP_NPARTS]; /* [0] is the palm's (always 0) */
} hp_pose;

int hp_pose_parse(const char *text, int nviews, hp_pose *out, char *err, size_t errlen);

/* Parses a comma-separated part list ("palm,index"): a bit per part in *mask. */
int hp_parts_parse(const char *text, unsigned *mask, char *err, size_t errlen);

#endif
