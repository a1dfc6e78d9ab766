/*
 * fuzz_blob.c - libFuzzer target for the component blob decoder (store/blob.h), the bytes the
 * service reads from hand.db. Input byte 0 selects the mode: even, the rest is taken as a blob
 * as is (so the CRC check itself is fuzzed); odd, the rest is a payload to which the target
 * appends its correct CRC, so that the fuzzer reaches the structure behind the checksum. A
 * decoded component must re-encode and decode to an equal component; the checked decoder must
 * take it exactly when the renderer's validator does, and then it is rendered alone without the
 * validator, as the store's readers render. Built with -DHP_FUZZ_REPLAY it replays files;
 * `fuzz_blob --make-seeds DIR SCENE.json...` writes seed blobs built from scene files.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "blob.h"
#include "hp_build.h"

#define EXPECT(cond)                                                                               \
    do {                                                                                           \
        if (!(cond)) {                                                                             \
            fprintf(stderr, "fuzz_blob: %s:%d: %s\n", __FILE__, __LINE__, #cond);                  \
            abort();                                                                               \
        }                                                                                          \
    } while (0)

static hp_renderer *renderer;

static void check_component(const hp_component *c, const uint8_t *blob, size_t n) {
    EXPECT(c->name && strcmp(c->name, "fuzz") == 0);
    for (uint32_t i = 0; i < c->ncurves; i++) {
        const hp_curve *k = &c->curves[i];
        EXPECT((uint64_t)k->first + k->count <= c->nverts);
        EXPECT((uint64_t)k->fold_first + k->fold_count <= c->nfolds);
    }
    for (uint32_t i = 0; i < c->nfolds; i++) EXPECT(c->folds[i].curve < c->ncurves);
    uint8_t *again = NULL;
    size_t len = 0;
    int rc = store_blob_encode(c, &again, &len);
    EXPECT(rc == STORE_OK || rc == STORE_EINVAL); /* a decoded component may be non-canonical */
    if (rc == STORE_OK) {
        hp_component *d = NULL;
        char err[256];
        EXPECT(store_blob_decode(again, len, "fuzz", &d, err, sizeof err) == STORE_OK);
        EXPECT(store_component_equal(c, d));
        hp_component_free(d);
        free(again);
    }
    const hp_component *cs[1] = {c};
    int32_t smax = -1;
    for (uint32_t i = 0; i < c->ncurves; i++) {
        if (c->curves[i].above > smax) smax = c->curves[i].above;
        if (c->curves[i].below > smax) smax = c->curves[i].below;
    }
    if (smax > 4096) return; /* the validator bounds surfaces by the scene's count */
    hp_scene sc = {cs, 1, (uint32_t)(smax + 1), NULL, NULL};
    char err[256] = "";
    int valid = hp_validate(&sc, err, sizeof err) == 0;
    /* the store's readers decode with the check and render without validating: that path */
    hp_component *k = NULL;
    rc = store_blob_decode_checked(blob, n, "fuzz", sc.nsurfaces, &k, err, sizeof err);
    EXPECT(valid ? rc == STORE_OK && k : rc == STORE_ECORRUPT && !k && err[0]);
    if (!k) return;
    const hp_component *ks[1] = {k};
    hp_scene sk = {ks, 1, sc.nsurfaces, NULL, NULL};
    hp_result res;
    rc = hp_render(renderer, &sk, HP_RENDER_NO_VALIDATE | HP_RENDER_SELF_CHECK, &res, err,
                   sizeof err);
    hp_component_free(k);
    /* corpus/presplit-flag-false-curves-cross.fuzzblob: a false HP_COMP_PRESPLIT used to pass
     * to the sweep and end in HP_EINTERNAL; the checked decoder (the validator) refuses it */
    EXPECT(rc == 0 || (rc < 0 && rc != HP_EINTERNAL && err[0]));
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    if (!renderer) renderer = hp_renderer_new();
    EXPECT(renderer);
    if (size == 0 || size > 1 << 16) return 0;
    uint8_t *blob = malloc(size + 4);
    EXPECT(blob);
    size_t n = size - 1;
    memcpy(blob, data + 1, n);
    if (data[0] & 1) {
        uint32_t crc = store_crc32(0, blob, n);
        for (int k = 0; k < 4; k++) blob[n++] = (uint8_t)(crc >> (8 * k));
    }
    hp_component *c = NULL;
    char err[256] = "";
    int rc = store_blob_decode(blob, n, "fuzz", &c, err, sizeof err);
    if (rc) {
        EXPECT(c == NULL && (rc == STORE_ECORRUPT || rc == STORE_EFORMAT || rc == STORE_ENOMEM ||
                             rc == STORE_EINVAL));
        EXPECT(err[0] != 0);
    } else {
        EXPECT(c != NULL);
        check_component(c, blob, n);
        hp_component_free(c);
    }
    free(blob);
    return 0;
}

#ifdef HP_FUZZ_REPLAY
#include "fuzz_replay.h"
#include "scene_json.h"

/* Seeds: every component of the scene files as a blob, raw (mode 0) and as payload (mode 1). */
static int make_seeds(const char *dir, int n, char **files) {
    int written = 0;
    for (int i = 0; i < n; i++) {
        FILE *f = fopen(files[i], "rb");
        if (!f) return 1;
        static char buf[1 << 20];
        size_t len = fread(buf, 1, sizeof buf, f);
        fclose(f);
        hp_scenefile *sf = NULL;
        if (hp_scenefile_parse(buf, len, &sf, NULL, 0)) continue;
        const hp_scene *sc = hp_scenefile_scene(sf);
        for (uint32_t k = 0; k < sc->ncomponents; k++) {
            uint8_t *b = NULL;
            size_t bl = 0;
            if (store_blob_encode(sc->components[k], &b, &bl)) continue;
            for (int mode = 0; mode < 2; mode++) {
                char path[4096];
                snprintf(path, sizeof path, "%s/%s-%u-%d.blob", dir,
                         strrchr(files[i], '/') ? strrchr(files[i], '/') + 1 : files[i], k, mode);
                FILE *o = fopen(path, "wb");
                if (!o) return 1;
                fputc(mode, o);
                fwrite(b, 1, mode ? bl - 4 : bl, o); /* mode 1: without its CRC */
                fclose(o);
                written++;
            }
            free(b);
        }
        hp_scenefile_free(sf);
    }
    printf("fuzz_blob: wrote %d seeds\n", written);
    return 0;
}

int main(int argc, char **argv) {
    if (argc > 2 && strcmp(argv[1], "--make-seeds") == 0)
        return make_seeds(argv[2], argc - 3, argv + 3);
    int rc = fuzz_replay_main("fuzz_blob", argc, argv);
    hp_renderer_free(renderer);
    return rc;
}
#endif
