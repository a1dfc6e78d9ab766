/* test_pose_parse.c - the POSE text of the CLI and the service, and part lists: every field
 * read into its place, and every malformed text refused with a message naming what is wrong
 * (blanks, signs, hexadecimal, "inf" and trailing commas included, which the C library's number
 * parsers would let through). */
#include <math.h>
#include <string.h>

#include "hp_hand.h"
#include "hp_pose.h"
#include "hp_test.h"

#define NV 130

static void good(const char *text, int view, double roll, int t, int i, int m, int g, int p) {
    hp_pose ps;
    char err[256] = "";
    int rc = hp_pose_parse(text, NV, &ps, err, sizeof err);
    CHECKF(rc == 0, "'%s': %s", text, err);
    if (rc) return;
    int want[HP_NPARTS] = {0, t, i, m, g, p};
    CHECKF(ps.view == view && ps.roll_deg == roll && !memcmp(ps.setting, want, sizeof want),
           "'%s': view %d roll %g", text, ps.view, ps.roll_deg);
}

static void bad(const char *text, const char *why) {
    hp_pose ps;
    char err[256] = "";
    int rc = hp_pose_parse(text, NV, &ps, err, sizeof err);
    CHECKF(rc == -1 && strstr(err, why), "'%s': rc %d, message '%s', expected '%s'",
           text ? text : "(null)", rc, err, why);
}

#define FINGERS "thumb=1,index=2,middle=3,ring=4,pinky=5"

static void test_good(void) {
    good("view=7," FINGERS, 7, 0, 1, 2, 3, 4, 5);
    good("pinky=5,ring=4,middle=3,index=2,thumb=1,view=129", 129, 0, 1, 2, 3, 4, 5);
    good("view=0,roll=-12.5," FINGERS, 0, -12.5, 1, 2, 3, 4, 5);
    good("view=0,roll=360," FINGERS, 0, 360, 1, 2, 3, 4, 5);
    good("view=0,roll=-360," FINGERS, 0, -360, 1, 2, 3, 4, 5);
    good("view=0,roll=1e2," FINGERS, 0, 100, 1, 2, 3, 4, 5);
    good("view=0,roll=.5," FINGERS, 0, 0.5, 1, 2, 3, 4, 5);
    good("view=0,thumb=6,index=8,middle=7,ring=8,pinky=8", 0, 0, 6, 8, 7, 8, 8);
    good("view=00,thumb=01,index=0,middle=0,ring=0,pinky=0", 0, 0, 1, 0, 0, 0, 0);
}

static void test_bad(void) {
    bad(NULL, "view is required");
    bad("", "view is required");
    bad(FINGERS, "view is required");
    bad("view=0,thumb=1,index=2,middle=3,ring=4", "pinky is required");
    bad("view=130," FINGERS, "view must be an integer in [0, 129]");
    bad("view=-1," FINGERS, "view must be an integer in [0, 129]");
    bad("view=0,thumb=7,index=2,middle=3,ring=4,pinky=5", "thumb must be an integer in [0, 6]");
    bad("view=0,view=1," FINGERS, "view must be an integer in [0, 129], once");
    bad("view=0,thumb=1," FINGERS, "thumb must be an integer in [0, 6], once");
    bad("view=0,roll=1,roll=1," FINGERS, "roll must be a number");
    bad("view= 1," FINGERS, "view must be an integer");
    bad("view=+1," FINGERS, "view must be an integer");
    bad("view=0x1," FINGERS, "view must be an integer");
    bad("view=1.0," FINGERS, "view must be an integer");
    bad("view=1 ," FINGERS, "view must be an integer");
    bad("view=99999999999999999999," FINGERS, "view must be an integer");
    bad("view=0,roll=nan," FINGERS, "roll must be a number of degrees in [-360, 360]");
    bad("view=0,roll=inf," FINGERS, "roll must be a number of degrees");
    bad("view=0,roll=0x10," FINGERS, "roll must be a number of degrees");
    bad("view=0,roll= 5," FINGERS, "roll must be a number of degrees");
    bad("view=0,roll=360.5," FINGERS, "roll must be a number of degrees");
    bad("view=0,roll=-360.5," FINGERS, "roll must be a number of degrees");
    bad("view=0,roll=1e400," FINGERS, "roll must be a number of degrees");
    bad("view=0,roll=1-2," FINGERS, "roll must be a number of degrees");
    bad("view=0,roll=," FINGERS, "'roll=' has no usable value");
    bad("view=0,roll="
        "00000000000000000000000000000000000000000000000000000000000000000," FINGERS,
        "has no usable value");
    bad("view=0,," FINGERS, "'' is not key=value");
    bad("view=0," FINGERS ",", "a ',' ends the pose");
    bad("view=0,wrist=1," FINGERS, "unknown key 'wrist'");
    bad("view=0,palm=0," FINGERS, "unknown key 'palm'");
    bad("view=0,thumb," FINGERS, "'thumb' is not key=value");
}

/* Databases of up to 10,000 views (handpose build --views), and rolls too small for a double. */
static void test_wide(void) {
    hp_pose ps;
    char err[256] = "";
    CHECKF(hp_pose_parse("view=9999," FINGERS, 10000, &ps, err, sizeof err) == 0 && ps.view == 9999,
           "%s", err);
    CHECK(hp_pose_parse("view=10000," FINGERS, 10000, &ps, err, sizeof err) == -1 &&
          strstr(err, "[0, 9999]"));
    CHECKF(hp_pose_parse("view=1001,roll=1e-320," FINGERS, 10000, &ps, err, sizeof err) == 0 &&
               ps.view == 1001 && ps.roll_deg >= 0 && ps.roll_deg < 1e-300,
           "%s", err);
}

static void test_parts(void) {
    unsigned mask = 0;
    char err[256] = "";
    CHECK(hp_parts_parse("palm,index", &mask, err, sizeof err) == 0 && mask == 0x5);
    CHECK(hp_parts_parse("pinky,thumb,ring,middle,index,palm", &mask, err, sizeof err) == 0 &&
          mask == 0x3f);
    CHECK(hp_parts_parse("index,index", &mask, err, sizeof err) == -1 &&
          strstr(err, "named twice"));
    CHECK(hp_parts_parse("wrist", &mask, err, sizeof err) == -1 && strstr(err, "'wrist'"));
    CHECK(hp_parts_parse("", &mask, err, sizeof err) == -1 && strstr(err, "at least one"));
    CHECK(hp_parts_parse(NULL, &mask, err, sizeof err) == -1);
    CHECK(hp_parts_parse("palm,,index", &mask, err, sizeof err) == -1 && strstr(err, "''"));
    CHECK(hp_parts_parse("palm,", &mask, err, sizeof err) == -1 && strstr(err, "ends the list"));
}

/* A roll at a whole multiple of 90 degrees turns the output exactly (before 2026-12-22, roll=360
 * moved a point by an ulp against roll=0: sin(2 pi) is -2.4e-16). */
static void test_roll_exact(void) {
    static const double deg[] = {0, 90, 180, 270, 360, -90, -180, -270, -360, -0.0};
    static const double want_c[] = {1, 0, -1, 0, 1, 0, -1, 0, 1, 1};
    static const double want_s[] = {0, 1, 0, -1, 0, -1, 0, 1, 0, 0};
    for (size_t i = 0; i < sizeof deg / sizeof *deg; i++) {
        double c, s;
        hp_pose_roll_cos_sin(deg[i], &c, &s);
        CHECKF(c == want_c[i] && s == want_s[i], "roll %g: cos %.17g sin %.17g", deg[i], c, s);
    }
    /* elsewhere the plain functions of the angle in radians */
    static const double other[] = {45, 30, -135, 359.5, 1e-300, 89.999999999999986};
    for (size_t i = 0; i < sizeof other / sizeof *other; i++) {
        double c, s, a = other[i] * M_PI / 180;
        hp_pose_roll_cos_sin(other[i], &c, &s);
        CHECKF(c == cos(a) && s == sin(a), "roll %.17g: cos %.17g sin %.17g", other[i], c, s);
    }
}

int main(void) {
    REQUIRE(hp_hand_nsettings(1) == 7 && hp_hand_nsettings(2) == 9);
    test_roll_exact();
    test_good();
    test_bad();
    test_wide();
    test_parts();
    return hp_test_report("model_test_pose_parse");
}
