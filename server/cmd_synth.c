/*
 * cmd_synth.c - `handpose synth --pose POSE|--random SEED [--seed S] [--size N] [--noise SIGMA]
 * [--blur SIGMA] [--jpeg QUALITY] [--no-clutter] [--roll DEG] [--orthographic] [--distance MM]
 * -o IMG.png|IMG.jpg`: a synthetic glove photograph, with its ground truth as JSON on stdout.
 */
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "cli.h"
#include "hp_synth_image.h"

#define USAGE                                                                                      \
    "usage: handpose synth (--pose POSE | --random SEED) [--seed S] [--size N] [--noise SIGMA]\n"  \
    "                      [--blur SIGMA] [--jpeg QUALITY] [--no-clutter] [--roll DEG]\n"          \
    "                      [--orthographic] [--distance MM] -o IMG.png|IMG.jpg\n"

static int bad(const char *fmt, const char *a) {
    fprintf(stderr, "handpose synth: ");
    fprintf(stderr, fmt, a);
    fprintf(stderr, "\n" USAGE);
    return 2;
}

/* A finite decimal number in [lo, hi], the whole text (hexadecimal, "inf" and blanks refused;
 * an underflow is the tiny number it is). */
static int parse_num(const char *s, double lo, double hi, double *out) {
    char *end;
    errno = 0;
    double v = strtod(s, &end);
    int range = errno && !(errno == ERANGE && fabs(v) < 1);
    if (strspn(s, "0123456789+-.eE") != strlen(s)) return -1;
    if (end == s || *end || range || !isfinite(v) || v < lo || v > hi) return -1;
    *out = v;
    return 0;
}

/* A decimal integer in [0, hi] (digits only). */
static int parse_uint(const char *s, uint64_t hi, uint64_t *out) {
    if (!*s || strlen(s) > 20) return -1;
    for (const char *p = s; *p; p++)
        if (!isdigit((unsigned char)*p)) return -1;
    errno = 0;
    unsigned long long v = strtoull(s, NULL, 10);
    if (errno || v > hi) return -1;
    *out = v;
    return 0;
}

/* The output format from the file name: .png, .jpg or .jpeg (any case). */
static int out_format(const char *path) {
    const char *dot = strrchr(path, '.');
    if (!dot || strchr(dot, '/')) return HP_VISION_FORMAT_NONE;
    if (!strcasecmp(dot, ".png")) return HP_VISION_FORMAT_PNG;
    if (!strcasecmp(dot, ".jpg") || !strcasecmp(dot, ".jpeg")) return HP_VISION_FORMAT_JPEG;
    return HP_VISION_FORMAT_NONE;
}

typedef struct args {
    const char *pose, *random, *seed, *roll, *out;
    hp_synth_options opt;
} args;

/* 0, 1 after --help (printed), or 2 after a message on a bad argument. */
static int parse_args(int argc, char **argv, args *a) {
    memset(a, 0, sizeof *a);
    hp_synth_options_default(&a->opt);
    const char *size = NULL, *noise = NULL, *blur = NULL, *jpeg = NULL, *dist = NULL;
    int no_clutter = 0, ortho = 0;
    const hp_cli_opt opts[] = {{"--pose", NULL, &a->pose, NULL},
                               {"--random", NULL, &a->random, NULL},
                               {"--seed", NULL, &a->seed, NULL},
                               {"--roll", NULL, &a->roll, NULL},
                               {"-o", NULL, &a->out, NULL},
                               {"--size", NULL, &size, NULL},
                               {"--noise", NULL, &noise, NULL},
                               {"--blur", NULL, &blur, NULL},
                               {"--jpeg", NULL, &jpeg, NULL},
                               {"--distance", NULL, &dist, NULL},
                               {"--no-clutter", NULL, NULL, &no_clutter},
                               {"--orthographic", NULL, NULL, &ortho}};
    int rc = hp_cli_parse("synth", argc, argv, opts, sizeof opts / sizeof *opts, USAGE, NULL);
    if (rc) return rc;
    double d;
    uint64_t u;
    if (no_clutter) a->opt.clutter = 0;
    if (ortho) a->opt.orthographic = 1;
    if (size) {
        if (parse_uint(size, HP_SYNTH_MAX_SIZE, &u) || u < HP_SYNTH_MIN_SIZE)
            return bad("--size must be an integer in [32, 2048] pixels, not '%s'", size);
        a->opt.width = a->opt.height = (int)u;
    }
    if (noise) {
        if (parse_num(noise, 0, 255, &d))
            return bad("--noise must be a standard deviation in [0, 255], not '%s'", noise);
        a->opt.noise_sigma = d;
    }
    if (blur) {
        if (parse_num(blur, 0, 100, &d))
            return bad("--blur must be a standard deviation in [0, 100] pixels, not '%s'", blur);
        a->opt.blur_sigma = d;
    }
    if (jpeg) {
        if (parse_uint(jpeg, 100, &u) || u < 1)
            return bad("--jpeg must be a quality in [1, 100], not '%s'", jpeg);
        a->opt.jpeg_quality = (int)u;
    }
    if (dist) {
        if (parse_num(dist, 200, 100000, &d))
            return bad("--distance must be a camera distance in [200, 100000] mm, not '%s'", dist);
        a->opt.distance_mm = d;
    }
    if (!a->pose == !a->random)
        return bad("%sgive exactly one of --pose POSE or --random SEED", "");
    if (a->seed && !a->pose) return bad("%s--seed goes with --pose (--random has its own)", "");
    if (a->roll && a->pose && (!strncmp(a->pose, "roll=", 5) || strstr(a->pose, ",roll=")))
        return bad("%sgive the roll once: in --pose or as --roll", "");
    if (!a->out) return bad("%s-o IMG.png|IMG.jpg is required", "");
    if (out_format(a->out) == HP_VISION_FORMAT_NONE)
        return bad("-o '%s' must end in .png, .jpg or .jpeg", a->out);
    return 0;
}

/* The truth from the arguments: 0, 1 (failure) or 2 (bad input), messages printed. */
static int make_truth(const args *a, hp_synth_truth *t) {
    char err[512];
    uint64_t seed = 0;
    const uint64_t max_seed = UINT64_MAX;
    if (a->random && parse_uint(a->random, max_seed, &seed))
        return bad("--random must be a seed in [0, 18446744073709551615], not '%s'", a->random);
    if (a->seed && parse_uint(a->seed, max_seed, &seed))
        return bad("--seed must be an integer in [0, 18446744073709551615], not '%s'", a->seed);
    double roll = 0;
    if (a->roll && parse_num(a->roll, -360, 360, &roll))
        return bad("--roll must be a number of degrees in [-360, 360], not '%s'", a->roll);
    roll += 0.0; /* -0 reads as 0, as in a pose */
    int rc;
    if (a->pose) {
        hp_pose pose;
        if (hp_pose_parse(a->pose, HP_VIEWS_COUNT, &pose, err, sizeof err)) return bad("%s", err);
        if (a->roll) pose.roll_deg = roll;
        rc = hp_synth_from_pose(&pose, seed, t, err, sizeof err);
    } else {
        rc = hp_synth_random(seed, t, err, sizeof err);
        if (!rc && a->roll) t->roll_deg = roll;
    }
    if (rc) {
        fprintf(stderr, "handpose synth: %s\n", err);
        return rc == -1 ? 2 : 1;
    }
    return 0;
}

static int print_truth(void *json) {
    if (printf("%s\n", (const char *)json) >= 0 && !fflush(stdout)) return 0;
    fprintf(stderr, "handpose synth: cannot write to stdout; the image was not written\n");
    return -1;
}

int hp_cmd_synth(int argc, char **argv) {
    args a;
    int code = parse_args(argc, argv, &a);
    if (code) return code == 1 ? 0 : code;
    hp_synth_truth t;
    code = make_truth(&a, &t);
    if (code) return code;
    char err[512], *json = NULL;
    void *bytes = NULL;
    size_t len = 0;
    int rc = hp_synth_encode(&t, &a.opt, out_format(a.out), &bytes, &len, err, sizeof err);
    if (rc) {
        fprintf(stderr, "handpose synth: %s\n", err);
        return rc == -1 ? 2 : 1;
    }
    code = 1;
    if (hp_synth_truth_json(&t, &json)) {
        fprintf(stderr, "handpose synth: out of memory\n");
    } else {
        /* an image without its truth is no answer: the image replaces -o only once the truth
         * is out */
        code = hp_cli_write_file_if(a.out, bytes, len, print_truth, json) ? 1 : 0;
    }
    free(json);
    free(bytes);
    return code;
}
