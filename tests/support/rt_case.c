/* rt_case.c - see rt_case.h. */
#include "rt_case.h"
#include "rt_boundary.h"
#include "rt_zbuf.h"

#include <fcntl.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

const char *rt_stage_name(int stage) {
    static const char *const names[] = {"ok",     "build", "render", "check",
                                        "oracle", "geos",  "crash"};
    return stage >= 0 && stage <= RT_CRASH ? names[stage] : "?";
}

/* The labelled boundary against the polygons it came with, then the boundary-only render of
 * the same scene against it (its buffers are the renderer's: kept here across that render). */
static void check_boundary(hp_renderer *r, const rt_built *b, const hp_result *res,
                           rt_case_result *out) {
    char msg[400] = "";
    if (!rt_check_boundary(res, b->scene.nsurfaces, msg, sizeof msg)) {
        out->stage = RT_CHECK;
        snprintf(out->msg, sizeof out->msg, "%s", msg);
        return;
    }
    hp_result keep = *res, only;
    hp_bedge *e = malloc((res->nbedges + 1) * sizeof *e);
    double *xy = malloc((2 * (size_t)res->nbpoints + 1) * sizeof *xy);
    if (!e || !xy) {
        out->stage = RT_CHECK;
        snprintf(out->msg, sizeof out->msg, "boundary: out of memory");
    } else {
        if (res->nbedges) memcpy(e, res->bedges, res->nbedges * sizeof *e);
        if (res->nbpoints) memcpy(xy, res->bxy, 2 * (size_t)res->nbpoints * sizeof *xy);
        keep.bedges = e, keep.bxy = xy;
        int rc = hp_render(r, &b->scene, HP_RENDER_BOUNDARY | HP_RENDER_NO_POLYGONS, &only, msg,
                           sizeof msg);
        if (rc || only.npolygons || !rt_same_boundary(&keep, &only)) {
            out->stage = RT_CHECK;
            snprintf(out->msg, sizeof out->msg, "boundary only: %s",
                     rc ? msg : "differs from the boundary rendered with the polygons");
        }
    }
    free(e);
    free(xy);
}

int rt_case_run(rt_geos *g, hp_renderer *r, const rt_flat *s, unsigned build_options, rt_oracle *o,
                rt_case_result *out) {
    memset(out, 0, sizeof *out);
    rt_built b;
    char err[400] = "";
    int rc = rt_flat_build(s, build_options, &b, err, sizeof err);
    if (rc) {
        out->stage = RT_BUILD, out->code = rc;
        snprintf(out->msg, sizeof out->msg, "%s (%s)", err, hp_strerror(rc));
        rt_built_free(&b);
        return out->stage;
    }
    hp_result res;
    err[0] = 0;
    rc = hp_render(r, &b.scene, HP_RENDER_SELF_CHECK | HP_RENDER_BOUNDARY, &res, err, sizeof err);
    if (rc) {
        out->stage = RT_RENDER, out->code = rc;
        snprintf(out->msg, sizeof out->msg, "%s (%s)", err, hp_strerror(rc));
        rt_built_free(&b);
        return out->stage;
    }
    out->stats = res.stats;
    char msg[400] = "";
    /* The invariants of rt_check_flat that the oracle below does not imply: it compares every
     * surface with its expected visible region (those regions tile the footprint), and checks
     * that the polygons of one surface are disjoint and each connected. */
    int ck = rt_check_valid(g, &res, msg, sizeof msg);
    if (ck != 1) {
        out->stage = ck < 0 ? RT_GEOS : RT_CHECK;
        snprintf(out->msg, sizeof out->msg, "%s", msg);
    } else {
        int orc = rt_geos_oracle(g, s, &res, o, msg, sizeof msg);
        if (orc != 1) {
            out->stage = orc < 0 ? RT_GEOS : RT_ORACLE;
            snprintf(out->msg, sizeof out->msg, "%s", msg);
        }
    }
    if (out->stage == RT_OK && o->raster > 0) {
        /* An oracle that shares nothing with GEOS: paint the inputs back to front. */
        int32_t bb[4];
        rt_flat_bbox(s, bb);
        rt_image want = {0}, got = {0};
        if (rt_image_init(&want, o->raster, bb[0] - 1, bb[1] - 1, bb[2] + 1, bb[3] + 1) == 0 &&
            rt_image_init(&got, o->raster, bb[0] - 1, bb[1] - 1, bb[2] + 1, bb[3] + 1) == 0) {
            rt_zbuf_flat(&want, s);
            rt_zbuf_result(&got, &res);
            rt_zcmp c = rt_zbuf_compare(&want, &got);
            if (c.interior) {
                out->stage = RT_ORACLE;
                snprintf(out->msg, sizeof out->msg,
                         "raster: %zu interior pixels disagree, first at (%d, %d): expected %d, "
                         "got %d",
                         c.interior, c.first_i, c.first_j,
                         (int)want.label[(size_t)c.first_j * want.n + c.first_i],
                         (int)got.label[(size_t)c.first_j * got.n + c.first_i]);
            }
        }
        rt_image_free(&want);
        rt_image_free(&got);
    }
    if (out->stage == RT_OK) check_boundary(r, &b, &res, out);
    rt_built_free(&b);
    return out->stage;
}

int rt_case_run_isolated(rt_geos *g, hp_renderer *r, const rt_flat *s, unsigned opt, double tol,
                         rt_case_result *out) {
    int fd[2];
    memset(out, 0, sizeof *out);
    fflush(NULL);
    if (pipe(fd) != 0) return out->stage = RT_GEOS;
    pid_t pid = fork();
    if (pid == 0) {
        close(fd[0]);
        int devnull = open("/dev/null", O_WRONLY);
        if (devnull >= 0) dup2(devnull, 2); /* the sanitizer's report would drown the log */
        rt_oracle o = {.tol = tol};
        rt_case_result cr;
        rt_case_run(g, r, s, opt, &o, &cr);
        ssize_t w = write(fd[1], &cr, sizeof cr);
        _exit(w == (ssize_t)sizeof cr ? 0 : 1);
    }
    close(fd[1]);
    ssize_t got = pid > 0 ? read(fd[0], out, sizeof *out) : -1;
    close(fd[0]);
    int status = 0;
    if (pid > 0) waitpid(pid, &status, 0);
    if (pid < 0 || got != (ssize_t)sizeof *out || !WIFEXITED(status) || WEXITSTATUS(status)) {
        memset(out, 0, sizeof *out);
        out->stage = RT_CRASH;
        if (WIFSIGNALED(status))
            snprintf(out->msg, sizeof out->msg, "crashed with signal %d", WTERMSIG(status));
        else
            snprintf(out->msg, sizeof out->msg, "crashed (exit status %d)", WEXITSTATUS(status));
    }
    return out->stage;
}

static int keep_valid; /* the case being shrunk is a valid scene: keep it valid */

static int still_fails(rt_geos *g, hp_renderer *r, const rt_flat *s, unsigned opt, double tol,
                       int stage, int isolated) {
    char why[256];
    if (keep_valid && rt_geos_flat_valid(g, s, why, sizeof why) != 1) return 0;
    rt_oracle o = {.tol = tol, .raster = 96};
    rt_case_result cr;
    if (isolated) return rt_case_run_isolated(g, r, s, opt, tol, &cr) == stage;
    return rt_case_run(g, r, s, opt, &o, &cr) == stage;
}

static void remove_poly(rt_flat *s, size_t i) {
    for (size_t j = 0; j < s->polys[i].nrings; j++) free(s->polys[i].rings[j].xy);
    free(s->polys[i].rings);
    memmove(&s->polys[i], &s->polys[i + 1], (s->npolys - i - 1) * sizeof *s->polys);
    s->npolys--;
}

void rt_case_shrink(rt_geos *g, hp_renderer *r, rt_flat *s, unsigned opt, double tol, int stage,
                    int isolated) {
    char why[256];
    keep_valid = rt_geos_flat_valid(g, s, why, sizeof why) == 1;
    if (!s->fixed_frame) { /* keep the aux curves where they were while polygons go */
        int32_t bb[4];
        rt_flat_bbox(s, bb);
        s->fixed_frame = 1;
        s->frame_xmin = bb[0], s->frame_ymin = bb[1];
        if (!still_fails(g, r, s, opt, tol, stage, isolated)) s->fixed_frame = 0;
    }
    int progress = 1;
    while (progress) {
        progress = 0;
        for (size_t i = 0; i < s->npolys && s->npolys > 1;) {
            rt_flat t;
            rt_flat_copy(&t, s);
            remove_poly(&t, i);
            if (still_fails(g, r, &t, opt, tol, stage, isolated)) {
                rt_flat_free(s);
                *s = t;
                progress = 1;
            } else {
                rt_flat_free(&t);
                i++;
            }
        }
        for (size_t i = 0; i < s->npolys; i++)
            for (size_t j = 0; j < s->polys[i].nrings;) {
                if (s->polys[i].nrings == 1) break;
                rt_flat t;
                rt_flat_copy(&t, s);
                rt_poly *p = &t.polys[i];
                free(p->rings[j].xy);
                memmove(&p->rings[j], &p->rings[j + 1], (p->nrings - j - 1) * sizeof *p->rings);
                p->nrings--;
                if (still_fails(g, r, &t, opt, tol, stage, isolated)) {
                    rt_flat_free(s);
                    *s = t;
                    progress = 1;
                } else {
                    rt_flat_free(&t);
                    j++;
                }
            }
        for (size_t i = 0; i < s->npolys; i++)
            for (size_t j = 0; j < s->polys[i].nrings; j++)
                for (size_t k = 0; k < s->polys[i].rings[j].n && s->polys[i].rings[j].n > 3;) {
                    rt_flat t;
                    rt_flat_copy(&t, s);
                    rt_ring *rg = &t.polys[i].rings[j];
                    memmove(&rg->xy[2 * k], &rg->xy[2 * k + 2],
                            (rg->n - k - 1) * 2 * sizeof *rg->xy);
                    rg->n--;
                    if (still_fails(g, r, &t, opt, tol, stage, isolated)) {
                        rt_flat_free(s);
                        *s = t;
                        progress = 1;
                    } else {
                        rt_flat_free(&t);
                        k++;
                    }
                }
    }
}
