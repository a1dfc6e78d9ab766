/*
 * cmd_mesh.h - the pose's OBJ text, shared by `handpose mesh` and GET /mesh so both answer the
 * same bytes.
 *
 * Ownership: on success *buf is a malloc'd buffer of *len bytes (not NUL-terminated) that the
 * caller frees. Errors: 0, or -1 with a message in (err, errlen) and *buf NULL.
 */
#ifndef HP_CMD_MESH_H
#define HP_CMD_MESH_H

#include <stddef.h>

#include "hp_pose.h"

/* The full meshes of `pose` seen along the view (dir toward the viewer, up as stored): one
 * `g PART` group per part, view-space millimetres, roll applied. Touches no database, so a
 * caller may run it outside any lock once it has read the view. */
int hp_mesh_obj(const hp_pose *pose, const double dir[3], const double up[3], char **buf,
                size_t *len, char *err, size_t errlen);

#endif
