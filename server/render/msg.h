/*
 * msg.h - how the renderer's error messages name the caller's things: points in the caller's
 * units and surfaces by name where the scene has labels (hp_scene_labels), else grid values and
 * indices; names cut to a bounded length so that the reason after them fits the buffer.
 *
 * Each function writes a NUL-terminated string into buf (len > 0) and returns buf; none fails.
 */
#ifndef HP_MSG_H
#define HP_MSG_H

#include <stddef.h>

#include "hp_render.h"

/* Room enough for each kind of string below. */
#define HP_MSG_SURFACE_LEN 96
#define HP_MSG_CURVE_LEN 224

/* At most 64 bytes of name, cut at a UTF-8 character boundary, "..." after a cut. */
const char *hp_msg_name(const char *name, char *buf, size_t len);
/* "(x, y)" and "(x, y, z)" of grid values. */
const char *hp_msg_xy(const hp_scene_labels *lb, double x, double y, char *buf, size_t len);
const char *hp_msg_xyz(const hp_scene_labels *lb, double x, double y, double z, char *buf,
                       size_t len);
/* "surface 'NAME'", or "surface N" without names. */
const char *hp_msg_surface(const hp_scene_labels *lb, int32_t surface, char *buf, size_t len);
/* "component 'NAME' curve I (from (x, y) to (x, y))": the curve's ends locate it in the caller's
 * data, whose order the component's sorted curves need not keep. Curve i must be valid. */
const char *hp_msg_curve(const hp_scene_labels *lb, const hp_component *k, uint32_t i, char *buf,
                         size_t len);

#endif
