/*
 * hp_tri.h - triangle/segment proximity primitives in double precision, shared by the mesh
 * checks and the collision table.
 *
 * Ownership: pure functions on caller-owned points (3 doubles each); nothing is kept.
 * Errors: none; a degenerate triangle (coincident vertices) is measured as the segment or point
 * it is. The triangle-triangle functions read NaN coordinates as touching; the point and
 * segment ones give NaN (the mesh checks refuse NaN before they get there).
 *
 * Robustness: these are not exact predicates. They are used only where a margin separates the
 * answers that matter (a clearance of 0.25 mm, or meshes designed with millimetre gaps), and
 * every borderline case errs towards "touching": a segment that lies on a triangle's plane is
 * left to the distance terms, which see it at distance 0 when it overlaps. The plane tolerance
 * of hp_tri_seg_crosses is a height of 1e-9 |pq|, but at least 1e-12 |ab| |ac| |p - a| / |n|:
 * for a needle (width under about 1e-6 of its length) an edge crossing it less deeply than
 * about 1e-6 of its distance may be missed. On 200,000 random needles crossed by an edge sharing
 * a vertex, moved to 1e4 mm and checked exactly in 128-bit floating point: 5,084 such misses,
 * against 51,489 with the tolerance used before 2026-12-21 (1e-9 of the longest edge squared)
 * and 1,388 with one scaled by the area alone, which made valid slivers 0.001 wide read as
 * crossing; this one reads none so. The hand's meshes have no needles.
 */
#ifndef HP_TRI_H
#define HP_TRI_H

/* Squared distance from p to triangle abc. */
double hp_tri_point_dist2(const double p[3], const double a[3], const double b[3],
                          const double c[3]);

/* Squared distance between segments p1q1 and p2q2. */
double hp_tri_seg_dist2(const double p1[3], const double q1[3], const double p2[3],
                        const double q2[3]);

/* 1 if segment pq crosses (or touches) triangle abc; 0 if not or if pq lies in abc's plane. */
int hp_tri_seg_crosses(const double p[3], const double q[3], const double a[3], const double b[3],
                       const double c[3]);

/* 1 if the triangles intersect (including coplanar overlap and touching): at a distance of at
 * most 1e-12 of their longest edge, which rounding leaves where an exact test would say 0. */
int hp_tri_tri_intersect(const double *const a[3], const double *const b[3]);

/* Squared distance between two triangles (0 when they intersect). */
double hp_tri_tri_dist2(const double *const a[3], const double *const b[3]);

#endif
