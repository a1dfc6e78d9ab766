/*
 * hp_hand.h - the procedural right hand: six separate closed solids (palm and five fingers),
 * each finger with a fixed list of joint settings, posed in the hand frame.
 *
 * Hand frame (millimetres): origin at the wrist centre, +y from the wrist toward the middle
 * fingertip, the palm (volar side) faces -z and the back of the hand +z, so the thumb of this
 * right hand is on the -x side. Flexion bends fingers toward -z.
 *
 * Geometry. The palm is a superellipsoid slab 85 mm wide (x in [-42.5, 42.5]), 98 mm long
 * (y in [0, 98]) and 26 mm thick, convex, and star-shaped about its centre. Each finger is a
 * tube swept along a smooth planar skeleton: straight phalanges joined by circular arcs at the
 * PIP/DIP (thumb: MCP/IP) joints whose radius exceeds the tube radius, so that the tube never
 * folds onto itself; circular rings taper from base to tip; both ends are hemispheres. The
 * finger's base cap is a hemisphere centred at its MCP (thumb: CMC) joint centre, which lies
 * 1.5 mm plus the base radius away from the palm along the palm's outward normal: the cap ball
 * is then 1.5 mm from the (convex) palm, and since MCP flexion/abduction rotate the whole finger
 * about that centre and every proximal phalanx points away from the palm's tangent plane there,
 * no setting brings a finger into the palm. Fingers of different parts may touch for some
 * settings; hp_collide finds those combinations.
 *
 * Lengths (base cap centre to tip, mm): index 77.6, middle 80, ring 76.5, pinky 61.2; thumb 102
 * from its CMC centre (metacarpal 44, proximal 32, distal 18 + tip). Middle finger tip at y 189.
 * Base radius -> tip radius: index 8.5->6.6, middle 9->7, ring 8.3->6.5, pinky 7.3->5.7, thumb
 * 10->8.
 *
 * Joint settings (degrees). Fingers: mcp_flex, pip_flex, dip_flex, abduction (spread; positive
 * moves the finger away from the middle finger; for the middle finger positive is toward the
 * index, i.e. toward -x). Abduction 0 is the relaxed direction: index 3, middle 0, ring 3 and
 * pinky 8 degrees fanned out from +y.
 *
 *   index (9)         mcp  pip  dip  abd     middle (8)        mcp  pip  dip  abd
 *   0 straight          0    0    0    0     0 straight          0    0    0    0
 *   1 spread            0    0    0   15     1 spread_radial     0    0    0   10
 *   2 closed            0    0    0   -8     2 spread_ulnar      0    0    0  -10
 *   3 slight           20   20   15    0     3 slight           20   20   15    0
 *   4 half             45   45   30    0     4 half             45   45   30    0
 *   5 hook              0   90   60    0     5 hook              0   90   60    0
 *   6 mcp90            90    0    0    0     6 mcp90            90    0    0    0
 *   7 fist             85   95   45    0     7 fist             85   95   45    0
 *   8 spread_bent      30   30   20   12
 *
 *   ring (9) and pinky (9): the same table as the index.
 *
 * Thumb: its CMC centre sits below the palm's radial edge near the wrist (y 31, z -19).
 * cmc_abd lifts the thumb away from the palm (palmar abduction), then cmc_flex swings it across
 * in front of the palm toward the little finger; mcp_flex and ip_flex bend the phalanges the
 * same way (toward +x, +y, -z). The thumb never touches the palm, in any setting.
 *
 *   thumb (7)         cmc_flex cmc_abd mcp_flex ip_flex
 *   0 extended            0       0       0       0
 *   1 abducted            0      35       5       5
 *   2 relaxed            15      15      20      20
 *   3 flexed             30      10      45      50
 *   4 opposed            30      20      10      10
 *   5 tucked             50       5      35      40
 *   6 hyperextended     -10      -5     -10     -15
 *
 * Ownership: settings and names are static, never freed. hp_hand_part_mesh fills a caller-owned
 * hp_part_mesh with newly allocated arrays that hp_part_mesh_free releases (NULL-safe; zeroes
 * the struct).
 *
 * Errors: 0, -1 (bad part/setting/tessellation) or -2 (out of memory), with a message in
 * (err, errlen); err may be NULL.
 */
#ifndef HP_HAND_H
#define HP_HAND_H

#include <stddef.h>
#include <stdint.h>

#include "hp_mesh.h"

enum {
    HP_PART_PALM = 0,
    HP_PART_THUMB = 1,
    HP_PART_INDEX = 2,
    HP_PART_MIDDLE = 3,
    HP_PART_RING = 4,
    HP_PART_PINKY = 5,
    HP_NPARTS = 6,
};

#define HP_HAND_MAX_JOINTS 4
#define HP_HAND_MAX_SETTINGS 9
/* Gap between each finger's base cap and the palm, millimetres. */
#define HP_HAND_BASE_GAP_MM 1.5

typedef struct hp_hand_joint {
    const char *joint; /* "mcp_flex", ... */
    double deg;
} hp_hand_joint;

typedef struct hp_hand_setting {
    const char *name;
    int njoints; /* 4 for fingers and thumb, 0 for the palm */
    hp_hand_joint joints[HP_HAND_MAX_JOINTS];
} hp_hand_setting;

/*
 * Tessellation. Fingers: rings_per_phalanx ring intervals along each phalanx (denser where the
 * skeleton bends), ring_points points per ring, cap_rings latitude steps per hemispherical cap.
 * Palm: palm_rings latitude rings between its two poles (on the palm's front and back faces),
 * palm_points points per ring. Defaults (hp_hand_tess_default): 8, 20, 4, 20, 48, giving
 * 1240 triangles per finger and 1920 for the palm.
 */
typedef struct hp_hand_tess {
    uint32_t rings_per_phalanx; /* >= 2 */
    uint32_t ring_points;       /* >= 6 */
    uint32_t cap_rings;         /* >= 2 */
    uint32_t palm_rings;        /* >= 4 */
    uint32_t palm_points;       /* >= 8 */
} hp_hand_tess;

void hp_hand_tess_default(hp_hand_tess *t);

/*
 * A posed part. Besides the mesh it carries a tree of points inside the solid for the
 * preprocessing step that draws auxiliary curves:
 *   core[3*i]         core points. Finger: the ring centres along the skeleton, from the base
 *                     cap centre (the MCP/CMC joint centre, the root) to the tip cap centre.
 *                     Palm: the centre (root) followed by one hub per finger.
 *   core_parent[i]    parent of core point i (-1 for the root); the segment to the parent lies
 *                     inside the solid (finger: the previous ring centre; palm: the centre).
 *   vertex_core[v]    a core point such that the open segment from vertex v to it lies strictly
 *                     inside the solid: a finger vertex maps to the centre of its ring, an end
 *                     cap vertex to the cap centre; a palm vertex to the palm centre.
 *   hub[f]            palm only: the core point lying inside the palm on the straight line from
 *                     the centre toward finger f's base cap centre, 3 mm inside the surface
 *                     (f = 1..5; hub[0] unused and 0). Zero for fingers.
 */
typedef struct hp_part_mesh {
    int part, setting;
    hp_mesh mesh;
    double *core;
    uint32_t ncore;
    int32_t *core_parent;
    uint32_t *vertex_core;
    uint32_t hub[HP_NPARTS];
} hp_part_mesh;

void hp_part_mesh_free(hp_part_mesh *p);

const char *hp_hand_part_name(int part);  /* "palm", ...; NULL when out of range */
const char *hp_hand_part_color(int part); /* "#e61ae6", ...; NULL when out of range */
int hp_hand_nsettings(int part);          /* 1 for the palm; 0 when out of range */
const hp_hand_setting *hp_hand_setting_get(int part, int idx); /* NULL when out of range */

/* Builds the posed mesh of `part` in `setting` in the hand frame. tess NULL = default. */
int hp_hand_part_mesh(int part, int setting, const hp_hand_tess *tess, hp_part_mesh *out, char *err,
                      size_t errlen);

/* Smallest and largest angle of `joint` (0..3) over the part's settings, degrees (0, 0 when out
 * of range). Continuous poses stay within these bounds. */
void hp_hand_joint_range(int part, int joint, double *lo, double *hi);

/*
 * Builds a finger (thumb included) posed by continuous joint angles deg[0..3], in the order and
 * meaning of the setting table, each within hp_hand_joint_range (else -1 naming the joint). A
 * table setting's angles give the same mesh as hp_hand_part_mesh, bit for bit; out->setting is -1.
 */
int hp_hand_part_mesh_joints(int part, const double deg[HP_HAND_MAX_JOINTS],
                             const hp_hand_tess *tess, hp_part_mesh *out, char *err, size_t errlen);

#endif
