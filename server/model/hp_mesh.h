/*
 * hp_mesh.h - closed triangle meshes and the checks the renderer's preconditions rest on
 * (paper, section III: surfaces may meet only at their boundaries, so every part must be a
 * closed, outward-oriented, non-self-intersecting solid).
 *
 * Ownership: an hp_mesh owns its two arrays (malloc'd); hp_mesh_free releases them and zeroes the
 * struct; hp_mesh_free(NULL) is safe. Functions here never keep pointers to their arguments.
 *
 * Errors: checks return 0 when the property holds, otherwise a negative code (-1 invalid argument
 * or property violated, -2 out of memory) and a one-line message naming the first offending
 * element in the caller's buffer (err, errlen; err may be NULL).
 */
#ifndef HP_MESH_H
#define HP_MESH_H

#include <stddef.h>
#include <stdint.h>

typedef struct hp_mesh {
    double *v;     /* xyz, 3 per vertex */
    uint32_t *tri; /* 3 per triangle, counter-clockwise seen from outside */
    uint32_t nv, nt;
} hp_mesh;

void hp_mesh_free(hp_mesh *m);

/* Deep copy of src into *dst (dst is overwritten, not freed). 0 or -2. */
int hp_mesh_copy(hp_mesh *dst, const hp_mesh *src);

/*
 * Applies p' = M[:, 0..2] p + M[:, 3] to every vertex; m is row-major 3x4. A reflection
 * (negative determinant) would turn the mesh inside out, so then the triangles are reversed to
 * keep the outward orientation.
 */
void hp_mesh_transform(hp_mesh *mesh, const double m[12]);

/* Signed volume enclosed by the mesh: positive when the triangles face outward. */
double hp_mesh_signed_volume(const hp_mesh *m);

/* Indices in range, no repeated index in a triangle and area above 1e-12 * bbox diagonal^2. */
int hp_mesh_check_degenerate(const hp_mesh *m, char *err, size_t errlen);

/*
 * Closed and manifold: every directed edge occurs once and its reverse once (so every edge has
 * exactly two triangles with opposite directions), and the triangles around each vertex form a
 * single fan (no pinched vertices).
 */
int hp_mesh_check_closed(const hp_mesh *m, char *err, size_t errlen);

/*
 * No two triangles intersect except along shared vertices/edges: triangles sharing no vertex
 * must be disjoint; triangles sharing one vertex may meet only there; triangles sharing an edge
 * may not fold onto each other (coplanar, on one side of it), nor two share all three vertices.
 * Uses an AABB tree.
 */
int hp_mesh_check_self_intersection(const hp_mesh *m, char *err, size_t errlen);

/* All of the above plus positive signed volume. */
int hp_mesh_validate(const hp_mesh *m, char *err, size_t errlen);

#endif
