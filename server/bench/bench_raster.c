/*
 * bench_raster.c - the report's first section: for random valid poses, the object-space render
 * (exact polygons) against a z-buffer rasterisation of the full part meshes at 32 .. 2048 px.
 *
 * The error of a z-buffer image is measured exactly against the polygons: every polygon's
 * coverage of every pixel is accumulated as signed area (the scanline-area method of font
 * rasterisers: each edge adds its trapezoid's share to the cells it crosses, a prefix sum along
 * the row gives the covered area; holes run clockwise and cancel), and the wrongly labelled area
 * is sum over pixels of (1 - coverage of the pixel's z-buffer label), with background coverage
 * 1 - every label's. The share is that area over the polygons' total area. The same sums give
 * the polygons' area, checked against the shoelace formula (area_check).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hp_bench.h"
#include "hp_entry.h"
#include "hp_polyfill.h"
#include "hp_preprocess.h"
#include "hp_views.h"

static int fail(char *err, size_t errlen, const char *msg) {
    if (err && errlen) snprintf(err, errlen, "raster: %s", msg);
    return -1;
}

/* The pixel window: view-space units -> pixels (u right, v down). */
typedef struct win {
    double x0, y1, k;
    int side;
} win;

/* Adds the signed area of edge (x0, y0) -> (x1, y1) (pixels) to the cells of a (stride w). */
static void acc_line(double *a, int w, int h, double x0, double y0, double x1, double y1) {
    if (y0 == y1) return;
    double dir = 1;
    if (y0 > y1) {
        double t = x0;
        x0 = x1, x1 = t, t = y0, y0 = y1, y1 = t, dir = -1;
    }
    double dxdy = (x1 - x0) / (y1 - y0), x = x0;
    int ys = (int)floor(y0), ye = (int)ceil(y1);
    if (ys < 0 || ye > h || fmin(x0, x1) < 0 || fmax(x0, x1) > w - 2)
        return; /* the window holds every polygon with a margin: never happens */
    for (int y = ys; y < ye; y++) {
        double *row = a + (size_t)y * (size_t)w;
        double dy = fmin(y + 1.0, y1) - fmax((double)y, y0), xn = x + dxdy * dy, d = dy * dir;
        double xa = fmin(x, xn), xb = fmax(x, xn), xaf = floor(xa), xbc = ceil(xb);
        int xai = (int)xaf, xbi = (int)xbc;
        if (xbi <= xai + 1) {
            double xmf = 0.5 * (x + xn) - xaf;
            row[xai] += d - d * xmf;
            row[xai + 1] += d * xmf;
        } else {
            double s = 1 / (xb - xa), x0f = xa - xaf, x1f = xb - xbc + 1;
            double a0 = 0.5 * s * (1 - x0f) * (1 - x0f), am = 0.5 * s * x1f * x1f;
            row[xai] += d * a0;
            if (xbi == xai + 2) {
                row[xai + 1] += d * (1 - a0 - am);
            } else {
                double a1 = s * (1.5 - x0f);
                row[xai + 1] += d * (a1 - a0);
                for (int xi = xai + 2; xi < xbi - 1; xi++) row[xi] += d * s;
                row[xbi - 1] += d * (1 - (a1 + (xbi - xai - 3) * s) - am);
            }
            row[xbi] += d * am;
        }
        x = xn;
    }
}

/* Coverage of label lab's polygons, accumulated into a (stride side + 2), prefix-summed. */
static double label_cover(const hp_result *res, int lab, const win *wn, double *a) {
    int w = wn->side + 2;
    memset(a, 0, (size_t)w * (size_t)wn->side * sizeof *a);
    double shoelace = 0;
    for (uint32_t p = 0; p < res->npolygons; p++) {
        const hp_polygon *pg = &res->polygons[p];
        if ((int)pg->surface + 1 != lab) continue;
        for (uint32_t k = 0; k < pg->ring_count; k++) {
            const hp_ring *rg = &res->rings[pg->ring_first + k];
            const double *xy = res->xy + 2 * (size_t)rg->first;
            for (uint32_t i = 0; i < rg->count; i++) {
                uint32_t j = (i + 1) % rg->count;
                double ax = xy[2 * i], ay = xy[2 * i + 1], bx = xy[2 * j], by = xy[2 * j + 1];
                shoelace += ax * by - bx * ay;
                acc_line(a, w, wn->side, (ax - wn->x0) * wn->k, (wn->y1 - ay) * wn->k,
                         (bx - wn->x0) * wn->k, (wn->y1 - by) * wn->k);
            }
        }
    }
    for (int y = 0; y < wn->side; y++) {
        double *row = a + (size_t)y * (size_t)w, s = 0;
        for (int x = 0; x < wn->side; x++) {
            s += row[x];
            double c = fabs(s);
            row[x] = c > 1 ? 1 : c;
        }
    }
    return 0.5 * fabs(shoelace) * wn->k * wn->k;
}

/* The z-buffer image of the pose's meshes (quantised like the database) into r. */
static void zbuf(const hp_hand_meshes *hm, const double *rot, const hp_pose *pose, const win *wn,
                 hp_raster *r) {
    size_t np = (size_t)r->width * (size_t)r->height;
    for (size_t i = 0; i < np; i++) r->depth[i] = -INFINITY;
    memset(r->label, 0, np);
    static const double zero[3] = {0, 0, 0};
    for (int p = 0; p < HP_NPARTS; p++) {
        const hp_mesh *m = &hm->pm[p][pose->setting[p]].mesh;
        for (uint32_t t = 0; t < m->nt; t++) {
            double u[3], v[3], z[3];
            for (int k = 0; k < 3; k++) {
                hp_vertex q;
                hp_pre_quantise(rot, &m->v[3 * m->tri[3 * t + k]], &q);
                u[k] = ((double)q.x - wn->x0) * wn->k;
                v[k] = (wn->y1 - (double)q.y) * wn->k;
                z[k] = (double)q.z;
            }
            hp_raster_triangle(r, u, v, z, zero, (uint8_t)(p + 1));
        }
    }
}

/* The pose's window: the bounding box of its meshes and of its exact polygons, with a margin
 * of 3% and 2 pixels, so that both images hold everything. */
static void window_of(const hp_hand_meshes *hm, const double *rot, const hp_pose *pose,
                      const hp_result *res, int side, win *wn) {
    double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
    for (uint32_t i = 0; i < res->npoints; i++) {
        double x = res->xy[2 * i], y = res->xy[2 * i + 1];
        lo[0] = fmin(lo[0], x), hi[0] = fmax(hi[0], x), lo[1] = fmin(lo[1], y),
        hi[1] = fmax(hi[1], y);
    }
    for (int p = 0; p < HP_NPARTS; p++) {
        const hp_mesh *m = &hm->pm[p][pose->setting[p]].mesh;
        for (uint32_t i = 0; i < m->nv; i++) {
            hp_vertex q;
            hp_pre_quantise(rot, &m->v[3 * i], &q);
            lo[0] = fmin(lo[0], (double)q.x), hi[0] = fmax(hi[0], (double)q.x);
            lo[1] = fmin(lo[1], (double)q.y), hi[1] = fmax(hi[1], (double)q.y);
        }
    }
    double ext = fmax(hi[0] - lo[0], hi[1] - lo[1]) * 1.03;
    wn->side = side;
    wn->k = (side - 4) / ext;
    double cx = (lo[0] + hi[0]) / 2, cy = (lo[1] + hi[1]) / 2, half = side / 2.0 / wn->k;
    wn->x0 = cx - half, wn->y1 = cy + half;
}

static double median_of(double *v, int n) {
    return hpb_quantile(v, (size_t)n, 0.5);
}

int hpb_run_raster(const hp_complib *lib, const hp_poseset *ps, int nposes, int nsizes, int reps,
                   uint64_t seed, hpb_raster *out, char *err, size_t errlen) {
    memset(out, 0, sizeof *out);
    if (nposes < 1 || reps < 1 || nsizes < 1 || nsizes > HPB_RASTER_SIZES)
        return fail(err, errlen, "bad arguments");
    int nviews = hp_complib_nviews(lib), maxside = 32 << (nsizes - 1);
    hp_view *views = malloc((size_t)nviews * sizeof *views);
    hp_hand_meshes *hm = calloc(1, sizeof *hm);
    double *acc = malloc((size_t)(maxside + 2) * (size_t)maxside * sizeof *acc);
    double *errs = malloc((size_t)nposes * HPB_RASTER_SIZES * sizeof *errs);
    double *times = malloc((size_t)(nposes * (HPB_RASTER_SIZES + 4)) * sizeof *times);
    double *rep = malloc((size_t)reps * sizeof *rep);
    uint8_t *fill = malloc(HPB_QUERY_SIDE * HPB_QUERY_SIDE), *fine = malloc(96 * 96);
    hp_renderer *r = hp_renderer_new();
    hp_raster zr[HPB_RASTER_SIZES] = {0};
    int rc = -1, built = 0;
    if (!views || !hm || !acc || !errs || !times || !rep || !fill || !fine || !r) {
        fail(err, errlen, "out of memory");
        goto done;
    }
    if (hp_views_generate(nviews, views, NULL)) {
        fail(err, errlen, "views");
        goto done;
    }
    if (hp_hand_meshes_build(hm, NULL, err, errlen)) goto done;
    built = 1;
    for (int s = 0; s < nsizes; s++)
        if (hp_raster_init(&zr[s], 32 << s, 32 << s)) {
            fail(err, errlen, "out of memory");
            goto done;
        }
    out->nposes = nposes, out->nsizes = nsizes, out->reps = reps;
    uint64_t st = seed;
    for (int i = 0; i < nposes; i++) {
        uint32_t view = (uint32_t)(hpb_rand(&st) % (uint64_t)nviews);
        uint32_t code = ps->codes[hpb_rand(&st) % ps->ncodes];
        hp_pose pose;
        hp_pose_of_id(hp_pose_id((int)view, code), &pose);
        hp_result res;
        hp_feature f;
        hp_feature_frame fr;
        for (int k = 0; k < reps; k++) {
            double t0 = hpb_now();
            if (hp_complib_render(lib, r, &pose, (1u << HP_NPARTS) - 1, &res, err, errlen))
                goto done;
            rep[k] = (hpb_now() - t0) * 1e6;
        }
        times[i] = median_of(rep, reps);
        /* the exact polygons into the query's grids (res stays valid: no render in between) */
        for (int k = 0; k < reps; k++) {
            double t0 = hpb_now();
            hp_feature_from_result(&res, 1 / HP_MODEL_SCALE, &f, &fr);
            rep[k] = (hpb_now() - t0) * 1e6;
        }
        times[nposes + i] = median_of(rep, reps);
        for (int k = 0; k < reps; k++) {
            double t0 = hpb_now();
            hp_feature_sample_result(&res, 1 / HP_MODEL_SCALE, &fr, 96, fine);
            rep[k] = (hpb_now() - t0) * 1e6;
        }
        times[2 * nposes + i] = median_of(rep, reps);
        hp_polyfill_map m = {fr.cx, fr.cy, 0, HPB_QUERY_SIDE / (5 * fr.rg)};
        for (int k = 0; k < reps; k++) {
            double t0 = hpb_now();
            memset(fill, 0, HPB_QUERY_SIDE * HPB_QUERY_SIDE);
            hp_polyfill_result(&res, 1 / HP_MODEL_SCALE, &m, fill, HPB_QUERY_SIDE, HPB_QUERY_SIDE);
            rep[k] = (hpb_now() - t0) * 1e6;
        }
        times[3 * nposes + i] = median_of(rep, reps);
        const double *rot = views[view].rot;
        for (int s = 0; s < nsizes; s++) {
            win wn;
            window_of(hm, rot, &pose, &res, 32 << s, &wn);
            int zreps = reps > 3 && s >= 5 ? 3 : reps; /* the largest frames: fewer repeats */
            for (int k = 0; k < zreps; k++) {
                double t0 = hpb_now();
                zbuf(hm, rot, &pose, &wn, &zr[s]);
                rep[k] = (hpb_now() - t0) * 1e6;
            }
            times[(4 + s) * nposes + i] = median_of(rep, zreps);
            /* exact error of zr[s] against the polygons, label by label */
            int w = wn.side + 2;
            double wrong = 0, area = 0, polyarea = 0;
            for (int lab = 1; lab <= HP_NPARTS; lab++) {
                polyarea += label_cover(&res, lab, &wn, acc);
                for (int y = 0; y < wn.side; y++)
                    for (int x = 0; x < wn.side; x++) {
                        double c = acc[(size_t)y * (size_t)w + (size_t)x];
                        int z = zr[s].label[(size_t)y * (size_t)wn.side + (size_t)x];
                        area += c;
                        if (z == lab)
                            wrong += 1 - c;
                        else if (z == 0)
                            wrong += c;
                    }
            }
            errs[s * nposes + i] = area > 0 ? wrong / area : NAN;
            double chk = polyarea > 0 ? fabs(area - polyarea) / polyarea : 0;
            if (chk > out->area_check) out->area_check = chk;
        }
    }
    out->exact_us = median_of(times, nposes);
    out->coarse_us = median_of(times + nposes, nposes);
    out->fine_us = median_of(times + 2 * nposes, nposes);
    out->fill_us = median_of(times + 3 * nposes, nposes);
    for (int s = 0; s < nsizes; s++) {
        out->side[s] = 32 << s;
        out->zbuf_us[s] = median_of(times + (4 + s) * nposes, nposes);
        out->err_max[s] = hpb_quantile(errs + s * nposes, (size_t)nposes, 1.0);
        out->err_med[s] = median_of(errs + s * nposes, nposes);
    }
    rc = 0;
done:
    for (int s = 0; s < HPB_RASTER_SIZES; s++) hp_raster_free(&zr[s]);
    if (built) hp_hand_meshes_free(hm);
    free(hm), free(views), free(acc), free(errs), free(times), free(rep), free(fill), free(fine);
    hp_renderer_free(r);
    return rc;
}
