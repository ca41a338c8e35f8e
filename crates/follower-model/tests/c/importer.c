/* A small C importer of the packed FMU, portable to Linux (x86-64, aarch64), Windows and macOS:
 * it loads the FMU's binary from an unzipped FMU directory (dlopen, or LoadLibrary on Windows)
 * and runs
 * - the misuse catalogue of tests/fmu/test_misuse.py in C (null callbacks, wrong GUID, calls in
 *   the wrong state, a freed instance, bad value references, NaN inputs, doStep arguments, FMU
 *   state round trips and corrupted states), then frees everything;
 * - a closed loop: Example 1 (tests/fmu/test_closed_loop.py): the leader on the circle of
 *   radius 2 at 0.025 rad/s, the follower from (2.9, 0.3), both unicycles of model (1)
 *   integrated with RK4 over each 10 ms period with the FMU's (a, omega) held, for 30 s; it
 *   checks the FMU's e_p converged, and with --trace prints every step's outputs as the bits of
 *   the doubles (16 hex digits), so that runs of the binaries of two platforms can be compared
 *   bit for bit (tests/platforms).
 * The plant's sine and cosine are computed here from +, -, * and floor only (plant_sin_cos), not
 * by the C library, whose sin/cos differ between platforms in the last bit: with
 * -ffp-contract=off the importer's own arithmetic is the same on every IEEE 754 platform, so a
 * difference between two traces comes from the FMU binaries alone.
 * Exit status: the number of failed checks (0 = all passed), 100 for a usage or loading error;
 * valgrind's --error-exitcode (make test-memcheck) catches memory errors on top.
 *
 * Usage: importer FMU_DIR [--binaries FOLDER] [--trace] [--uri rooted]
 *   FMU_DIR holds modelDescription.xml, binaries/, resources/;
 *   FOLDER is the folder under binaries/ to load (default: this platform's FMI 2.0 folder,
 *   linux64, win64 or darwin64; aarch64-linux, the FMI 3.0 tuple, on Linux aarch64, for which
 *   FMI 2.0 has no name);
 *   --uri rooted passes the resource location as file:///dir without a drive letter on Windows
 *   (the form a POSIX path gives; under wine it names the current drive) instead of
 *   file:///C:/dir, the form Windows tools pass. */
#include <inttypes.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#ifdef _WIN32
#define WIN32_LEAN_AND_MEAN
#include <windows.h>
#undef ERROR /* wingdi.h's; the fmi2Status names below use it */
#else
#include <dlfcn.h>
#include <limits.h>
#endif

/* This platform's folder under binaries/ and the binary's file name extension. */
#if defined(_WIN32) && (defined(__x86_64__) || defined(_M_X64))
#define PLATFORM_FOLDER "win64"
#define LIBRARY_SUFFIX ".dll"
#elif defined(__APPLE__)
#define PLATFORM_FOLDER "darwin64"
#define LIBRARY_SUFFIX ".dylib"
#elif defined(__linux__) && defined(__x86_64__)
#define PLATFORM_FOLDER "linux64"
#define LIBRARY_SUFFIX ".so"
#elif defined(__linux__) && defined(__aarch64__)
#define PLATFORM_FOLDER "aarch64-linux"
#define LIBRARY_SUFFIX ".so"
#else
#error "importer.c: no FMU binary folder known for this platform"
#endif

typedef void *fmi2Component;
typedef void *fmi2FMUstate;
typedef unsigned int fmi2ValueReference;
typedef int fmi2Boolean;
typedef int fmi2Status;
enum { OK = 0, WARNING = 1, DISCARD = 2, ERROR = 3, FATAL = 4 };

typedef struct {
    void (*logger)(void *, const char *, fmi2Status, const char *, const char *, ...);
    void *(*allocateMemory)(size_t, size_t);
    void (*freeMemory)(void *);
    void (*stepFinished)(void *, fmi2Status);
    void *componentEnvironment;
} fmi2CallbackFunctions;

typedef fmi2Component (*Instantiate)(const char *, int, const char *, const char *,
                                     const fmi2CallbackFunctions *, fmi2Boolean, fmi2Boolean);
typedef void (*FreeInstance)(fmi2Component);
typedef fmi2Status (*OneArg)(fmi2Component);
typedef fmi2Status (*SetupExperiment)(fmi2Component, fmi2Boolean, double, double, fmi2Boolean,
                                      double);
typedef fmi2Status (*GetReal)(fmi2Component, const fmi2ValueReference *, size_t, double *);
typedef fmi2Status (*SetReal)(fmi2Component, const fmi2ValueReference *, size_t, const double *);
typedef fmi2Status (*GetInteger)(fmi2Component, const fmi2ValueReference *, size_t, int *);
typedef fmi2Status (*DoStep)(fmi2Component, double, double, fmi2Boolean);
typedef fmi2Status (*GetState)(fmi2Component, fmi2FMUstate *);
typedef fmi2Status (*SetState)(fmi2Component, fmi2FMUstate);
typedef fmi2Status (*StateSize)(fmi2Component, fmi2FMUstate, size_t *);
typedef fmi2Status (*Serialize)(fmi2Component, fmi2FMUstate, char *, size_t);
typedef fmi2Status (*Deserialize)(fmi2Component, const char *, size_t, fmi2FMUstate *);
typedef fmi2Status (*DirDeriv)(fmi2Component, const fmi2ValueReference *, size_t,
                               const fmi2ValueReference *, size_t, const double *, double *);
typedef fmi2Status (*SetDebugLogging)(fmi2Component, fmi2Boolean, size_t, const char *const *);
typedef fmi2Status (*GetRealStatus)(fmi2Component, int, double *);

static int failures = 0, checks = 0, messages = 0;
static char last_message[1024];

#define CHECK(cond)                                                                  \
    do {                                                                             \
        checks++;                                                                    \
        if (!(cond)) {                                                               \
            failures++;                                                              \
            fprintf(stderr, "importer.c:%d: check failed: %s\n", __LINE__, #cond);   \
        }                                                                            \
    } while (0)

static void logger(void *env, const char *name, fmi2Status status, const char *category,
                   const char *format, ...) {
    (void)env; (void)name; (void)status; (void)category;
    va_list ap;
    va_start(ap, format);
    vsnprintf(last_message, sizeof last_message, format, ap);
    va_end(ap);
    messages++;
}

/* The contents of a file (NUL-terminated, malloc'ed) or NULL. */
static char *slurp(const char *path) {
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *text = malloc((size_t)n + 1);
    size_t got = fread(text, 1, (size_t)n, f);
    text[got] = '\0';
    fclose(f);
    return text;
}

/* The value reference of variable `name` in the model description (exit on absence). */
static fmi2ValueReference vr_of(const char *xml, const char *name) {
    char needle[128];
    snprintf(needle, sizeof needle, "name=\"%s\"", name);
    const char *at = strstr(xml, needle);
    const char *v = at ? strstr(at, "valueReference=\"") : NULL;
    if (!v) {
        fprintf(stderr, "importer: no variable %s in modelDescription.xml\n", name);
        exit(100);
    }
    return (fmi2ValueReference)strtoul(v + strlen("valueReference=\""), NULL, 10);
}

/* -- loading the binary ----------------------------------------------------------------------- */
#ifdef _WIN32
typedef HMODULE Library;
static Library library_open(const char *path) {
    char native[4096];
    snprintf(native, sizeof native, "%s", path);
    for (char *p = native; *p; p++)
        if (*p == '/') *p = '\\'; /* LoadLibrary wants backslashes */
    return LoadLibraryExA(native, NULL, LOAD_WITH_ALTERED_SEARCH_PATH);
}
static void *library_symbol(Library lib, const char *name) {
    return (void *)GetProcAddress(lib, name);
}
static void library_close(Library lib) { FreeLibrary(lib); }
static const char *library_error(void) {
    static char text[64];
    snprintf(text, sizeof text, "Windows error %lu", (unsigned long)GetLastError());
    return text;
}
#else
typedef void *Library;
static Library library_open(const char *path) { return dlopen(path, RTLD_NOW | RTLD_LOCAL); }
static void *library_symbol(Library lib, const char *name) { return dlsym(lib, name); }
static void library_close(Library lib) { dlclose(lib); }
static const char *library_error(void) {
    const char *e = dlerror();
    return e ? e : "unknown error";
}
#endif

static void *sym(Library lib, const char *name) {
    void *f = library_symbol(lib, name);
    if (!f) {
        fprintf(stderr, "importer: %s not exported: %s\n", name, library_error());
        exit(100);
    }
    return f;
}

/* The FMU's functions and value references, file-wide: this is one test program. */
static Instantiate instantiate;
static FreeInstance free_instance;
static SetupExperiment setup;
static OneArg enter, exit_init, terminate, reset, cancel;
static GetReal get_real;
static SetReal set_real;
static GetInteger get_integer;
static DoStep do_step;
static GetState get_state, free_state;
static SetState set_state;
static StateSize state_size;
static Serialize serialize;
static Deserialize deserialize;
static DirDeriv dir_deriv;
static SetDebugLogging debug_logging;
static GetRealStatus real_status;
static fmi2ValueReference rel_x, rel_y, rel_vx, rel_vy, theta, v, v_min, k11;
static fmi2ValueReference a, omega, e_px, e_py, u1, u2, limited;

static void load_functions(Library lib) {
    instantiate = (Instantiate)sym(lib, "fmi2Instantiate");
    free_instance = (FreeInstance)sym(lib, "fmi2FreeInstance");
    setup = (SetupExperiment)sym(lib, "fmi2SetupExperiment");
    enter = (OneArg)sym(lib, "fmi2EnterInitializationMode");
    exit_init = (OneArg)sym(lib, "fmi2ExitInitializationMode");
    terminate = (OneArg)sym(lib, "fmi2Terminate");
    reset = (OneArg)sym(lib, "fmi2Reset");
    cancel = (OneArg)sym(lib, "fmi2CancelStep");
    get_real = (GetReal)sym(lib, "fmi2GetReal");
    set_real = (SetReal)sym(lib, "fmi2SetReal");
    get_integer = (GetInteger)sym(lib, "fmi2GetInteger");
    do_step = (DoStep)sym(lib, "fmi2DoStep");
    get_state = (GetState)sym(lib, "fmi2GetFMUstate");
    set_state = (SetState)sym(lib, "fmi2SetFMUstate");
    free_state = (GetState)sym(lib, "fmi2FreeFMUstate");
    state_size = (StateSize)sym(lib, "fmi2SerializedFMUstateSize");
    serialize = (Serialize)sym(lib, "fmi2SerializeFMUstate");
    deserialize = (Deserialize)sym(lib, "fmi2DeSerializeFMUstate");
    dir_deriv = (DirDeriv)sym(lib, "fmi2GetDirectionalDerivative");
    debug_logging = (SetDebugLogging)sym(lib, "fmi2SetDebugLogging");
    real_status = (GetRealStatus)sym(lib, "fmi2GetRealStatus");
}

static void load_value_references(const char *xml) {
    rel_x = vr_of(xml, "rel_x"), rel_y = vr_of(xml, "rel_y");
    rel_vx = vr_of(xml, "rel_vx"), rel_vy = vr_of(xml, "rel_vy");
    theta = vr_of(xml, "theta"), v = vr_of(xml, "v");
    v_min = vr_of(xml, "v_min"), k11 = vr_of(xml, "K[1,1]");
    a = vr_of(xml, "a"), omega = vr_of(xml, "omega");
    e_px = vr_of(xml, "e_px"), e_py = vr_of(xml, "e_py");
    u1 = vr_of(xml, "u1"), u2 = vr_of(xml, "u2");
    limited = vr_of(xml, "limited");
}

/* The resource location of FMU_DIR as a file: URI. Windows: file:///C:/dir/resources, as Windows
 * tools pass it (unless `rooted`: file:///dir/resources, the drive left out); POSIX:
 * file:///abs/dir/resources. Bytes outside RFC 3986's unreserved set and '/' are %-encoded. */
static void resource_uri(const char *dir, int rooted, char *uri, size_t size) {
    char full[4096];
#ifdef _WIN32
    if (!GetFullPathNameA(dir, sizeof full, full, NULL)) {
        fprintf(stderr, "importer: no full path for %s: %s\n", dir, library_error());
        exit(100);
    }
    for (char *p = full; *p; p++)
        if (*p == '\\') *p = '/';
    if (rooted && full[0] && full[1] == ':') memmove(full, full + 2, strlen(full + 2) + 1);
#else
    (void)rooted;
    char *real = realpath(dir, NULL);
    if (!real) { fprintf(stderr, "importer: no such directory %s\n", dir); exit(100); }
    snprintf(full, sizeof full, "%s", real);
    free(real);
#endif
    size_t n = (size_t)snprintf(uri, size, "file://%s", full[0] == '/' ? "" : "/");
    for (const unsigned char *p = (const unsigned char *)full; *p && n + 4 < size; p++) {
        if ((*p >= 'A' && *p <= 'Z') || (*p >= 'a' && *p <= 'z') || (*p >= '0' && *p <= '9') ||
            strchr("-._~/:", *p))
            uri[n++] = (char)*p;
        else
            n += (size_t)snprintf(uri + n, size - n, "%%%02X", *p);
    }
    uri[n] = '\0';
    snprintf(uri + n, size - n, "/resources");
}

/* The misuse catalogue of tests/fmu/test_misuse.py: every call must be refused or answered as the
 * standard says, and nothing may crash or leak. */
static void misuse_catalogue(const char *guid, const char *uri) {
    fmi2CallbackFunctions cb = {logger, NULL, NULL, NULL, NULL};
    double x, y[2];
    int n;

    /* -- instantiation ---------------------------------------------------------------------- */
    CHECK(instantiate("c", 1, guid, uri, NULL, 0, 0) == NULL); /* null callbacks */
    int before = messages;
    CHECK(instantiate("c", 1, "{wrong}", uri, &cb, 0, 0) == NULL);
    CHECK(messages > before && strstr(last_message, "GUID"));
    CHECK(instantiate("c", 1, NULL, uri, &cb, 0, 0) == NULL);
    CHECK(instantiate(NULL, 1, guid, uri, &cb, 0, 0) == NULL);
    CHECK(instantiate("c", 0, guid, uri, &cb, 0, 0) == NULL); /* model exchange */
    CHECK(instantiate("c", 1, guid, "http://example.org/r", &cb, 0, 0) == NULL);
    CHECK(instantiate("c", 1, guid, NULL, &cb, 0, 0) == NULL);

    /* -- calls in the wrong state ----------------------------------------------------------- */
    fmi2Component c = instantiate("c", 1, guid, uri, &cb, 0, 1);
    CHECK(c != NULL);
    if (!c) return;
    CHECK(do_step(c, 0.0, 0.01, 1) == ERROR);
    CHECK(get_real(c, &a, 1, &x) == ERROR);
    CHECK(exit_init(c) == ERROR);
    CHECK(cancel(c) == ERROR);
    CHECK(setup(c, 0, 0.0, 0.0, 1, 10.0) == OK);
    CHECK(enter(c) == OK);
    CHECK(exit_init(c) == OK);
    CHECK(setup(c, 0, 0.0, 0.0, 0, 0.0) == ERROR);
    double k = -20.0;
    CHECK(set_real(c, &k11, 1, &k) == ERROR); /* fixed parameter after initialization */
    CHECK(set_real(c, &a, 1, &k) == ERROR);   /* an output */

    /* -- null pointers, bad value references, NaN ------------------------------------------- */
    CHECK(get_real(NULL, &a, 1, &x) == ERROR);
    CHECK(do_step(NULL, 0.0, 0.01, 1) == ERROR);
    free_instance(NULL);
    CHECK(get_real(c, NULL, 1, &x) == ERROR);
    CHECK(get_real(c, &a, 1, NULL) == ERROR);
    CHECK(get_real(c, NULL, 0, NULL) == OK);
    fmi2ValueReference unknown = 999;
    CHECK(get_real(c, &unknown, 1, &x) == ERROR);
    CHECK(get_integer(c, &rel_x, 1, &n) == ERROR); /* a Real through fmi2GetInteger */
    CHECK(get_real(c, &limited, 1, &x) == ERROR);  /* the Integer through fmi2GetReal */
    CHECK(get_integer(c, &limited, 1, &n) == OK && n >= 0 && n < 16);
    double bad[] = {NAN, INFINITY, -INFINITY};
    for (int i = 0; i < 3; i++) CHECK(set_real(c, &rel_x, 1, &bad[i]) == ERROR);
    double speed = 0.2;
    CHECK(set_real(c, &v, 1, &speed) == OK);
    fmi2ValueReference outs[] = {a, omega};
    CHECK(get_real(c, outs, 2, y) == OK && isfinite(y[0]) && isfinite(y[1]));
    double seed = 1.0, deriv = NAN;
    CHECK(dir_deriv(c, &a, 1, &rel_x, 1, &seed, &deriv) == OK && isfinite(deriv));
    CHECK(dir_deriv(c, &rel_x, 1, &a, 1, &seed, &deriv) == ERROR);
    const char *cats[] = {"logNothing"};
    CHECK(debug_logging(c, 1, 1, cats) == ERROR);

    /* -- FMU state -------------------------------------------------------------------------- */
    fmi2FMUstate s = NULL, s2 = NULL, freed;
    size_t size = 0;
    CHECK(get_state(c, &s) == OK && s != NULL);
    CHECK(state_size(c, s, &size) == OK && size > 0);
    char *buf = malloc(size);
    CHECK(serialize(c, s, buf, size - 1) == ERROR); /* short buffer */
    CHECK(serialize(c, s, buf, size) == OK);
    fmi2Component other = instantiate("other", 1, guid, uri, &cb, 0, 0);
    CHECK(other != NULL);
    CHECK(set_state(other, s) == ERROR); /* a state of another instance */
    CHECK(deserialize(other, buf, size, &s2) == OK && s2 != NULL);
    CHECK(set_state(other, s2) == OK);
    CHECK(enter(other) == OK); /* values are readable from Initialization Mode on */
    CHECK(get_real(other, &v, 1, &x) == OK && x == speed);
    buf[8] ^= 1; /* the format version */
    fmi2FMUstate s3 = NULL;
    CHECK(deserialize(other, buf, size, &s3) == ERROR && s3 == NULL);
    CHECK(deserialize(other, buf, 3, &s3) == ERROR);
    free(buf);
    freed = s;
    CHECK(free_state(c, &s) == OK && s == NULL);
    CHECK(set_state(c, freed) == ERROR); /* freed state */
    CHECK(free_state(c, &freed) == ERROR);
    CHECK(set_state(c, (fmi2FMUstate)&k) == ERROR); /* not a state at all */
    /* s2 stays live: freeing `other` must free it (valgrind's leak check sees it). */

    /* -- doStep arguments ------------------------------------------------------------------- */
    CHECK(do_step(c, 0.0, 0.01, 1) == OK);
    CHECK(real_status(c, 2, &x) == OK && fabs(x - 0.01) < 1e-15);
    CHECK(do_step(c, 0.5, 0.01, 1) == ERROR); /* off the FMU's clock: mode Error */
    CHECK(do_step(c, 0.01, 0.01, 1) == ERROR);
    CHECK(get_real(c, &rel_x, 1, &x) == OK); /* still readable */
    CHECK(reset(c) == OK);
    CHECK(enter(c) == OK && exit_init(c) == OK);
    CHECK(do_step(c, 0.0, 0.0, 1) == ERROR);
    CHECK(reset(c) == OK && enter(c) == OK && exit_init(c) == OK);
    CHECK(do_step(c, 0.0, -0.01, 1) == ERROR);
    CHECK(reset(c) == OK && setup(c, 0, 0.0, 0.0, 1, 0.05) == OK);
    CHECK(enter(c) == OK && exit_init(c) == OK);
    CHECK(do_step(c, 0.0, 0.1, 1) == ERROR); /* past the stop time */
    CHECK(reset(c) == OK);
    double zero = 0.0;
    CHECK(set_real(c, &v_min, 1, &zero) == ERROR);
    CHECK(enter(c) == OK && exit_init(c) == OK && terminate(c) == OK);
    CHECK(do_step(c, 0.0, 0.01, 1) == ERROR); /* after terminate */

    /* -- a freed instance ------------------------------------------------------------------- */
    free_instance(c);
    CHECK(get_real(c, &a, 1, &x) == ERROR); /* rejected by the registry, never read */
    CHECK(do_step(c, 0.0, 0.01, 1) == ERROR);
    free_instance(c); /* a second free is ignored */
    free_instance(other);

    /* -- many instantiate/free cycles (the leak check counts what is left) ------------------ */
    for (int i = 0; i < 200; i++) {
        fmi2Component t = instantiate("cycle", 1, guid, uri, &cb, 0, 0);
        fmi2FMUstate ts = NULL;
        CHECK(t != NULL && enter(t) == OK && exit_init(t) == OK);
        CHECK(do_step(t, 0.0, 0.01, 1) == OK && get_state(t, &ts) == OK);
        free_instance(t);
    }

}

/* -- the closed loop -------------------------------------------------------------------------- */

/* sin(x) and cos(x) from +, -, * and floor only: Cody-Waite reduction by pi/2 (fdlibm's 33-bit
 * split of pi/2, exact products for |k| < 2^20) and Taylor polynomials to x^17 / x^16 on
 * [-pi/4, pi/4] (truncation below 1e-19). Within a few ulp of the true values for |x| < 1e5: a
 * plant model's accuracy, and the same bits on every IEEE 754 platform (no FMA contraction). */
static void plant_sin_cos(double x, double *s, double *c) {
    const double two_over_pi = 6.36619772367581382433e-01;
    const double pio2_hi = 1.57079632673412561417e+00; /* the first 33 bits of pi/2 */
    const double pio2_lo = 6.07710050650619224932e-11; /* pi/2 - pio2_hi */
    double k = floor(x * two_over_pi + 0.5);
    double r = (x - k * pio2_hi) - k * pio2_lo, r2 = r * r;
    double sn = r * (1.0 + r2 * (-1.0 / 6 + r2 * (1.0 / 120 + r2 * (-1.0 / 5040 + r2 *
                (1.0 / 362880 + r2 * (-1.0 / 39916800 + r2 * (1.0 / 6227020800.0 + r2 *
                (-1.0 / 1307674368000.0 + r2 * (1.0 / 355687428096000.0)))))))));
    double cs = 1.0 + r2 * (-1.0 / 2 + r2 * (1.0 / 24 + r2 * (-1.0 / 720 + r2 *
                (1.0 / 40320 + r2 * (-1.0 / 3628800 + r2 * (1.0 / 479001600.0 + r2 *
                (-1.0 / 87178291200.0 + r2 * (1.0 / 20922789888000.0))))))));
    long q = (long)k % 4;
    if (q < 0) q += 4;
    switch (q) {
    case 0: *s = sn; *c = cs; break;
    case 1: *s = cs; *c = -sn; break;
    case 2: *s = -sn; *c = -cs; break;
    default: *s = -cs; *c = sn; break;
    }
}

/* A unicycle of model (1): position, heading, speed. */
typedef struct { double x, y, theta, v; } Unicycle;

static Unicycle unicycle_rate(Unicycle q, double acc, double turn) {
    double s, c;
    plant_sin_cos(q.theta, &s, &c);
    Unicycle d = {q.v * c, q.v * s, turn, acc};
    return d;
}

static Unicycle plus_scaled(Unicycle q, double h, Unicycle d) {
    Unicycle r = {q.x + h * d.x, q.y + h * d.y, q.theta + h * d.theta, q.v + h * d.v};
    return r;
}

/* One RK4 step of model (1) over h with (acc, turn) held (tests/fmu/fmu_support.py's rk4). */
static Unicycle rk4(Unicycle q, double acc, double turn, double h) {
    Unicycle k1 = unicycle_rate(q, acc, turn);
    Unicycle k2 = unicycle_rate(plus_scaled(q, 0.5 * h, k1), acc, turn);
    Unicycle k3 = unicycle_rate(plus_scaled(q, 0.5 * h, k2), acc, turn);
    Unicycle k4 = unicycle_rate(plus_scaled(q, h, k3), acc, turn);
    Unicycle r = {
        q.x + (h / 6.0) * (k1.x + 2.0 * k2.x + 2.0 * k3.x + k4.x),
        q.y + (h / 6.0) * (k1.y + 2.0 * k2.y + 2.0 * k3.y + k4.y),
        q.theta + (h / 6.0) * (k1.theta + 2.0 * k2.theta + 2.0 * k3.theta + k4.theta),
        q.v + (h / 6.0) * (k1.v + 2.0 * k2.v + 2.0 * k3.v + k4.v),
    };
    return r;
}

static uint64_t bits_of(double x) {
    uint64_t b;
    memcpy(&b, &x, sizeof b);
    return b;
}

/* Example 1 closed by the FMU with its default parameters (K1, Example 1's d(t)): 30 s at
 * 10 ms. The slowest closed-loop pole of K1 per axis is about -0.42/s, so the initial 0.54 m
 * error has decayed to about 2e-6 m by 30 s and ||e_p|| sits at the circle's forced response,
 * 6.3e-5 m (tests/fmu/test_closed_loop.py derives it): the check below, 2e-4 m, fails for a
 * loop that did not converge. With `trace`, every step's inputs and outputs go to stdout. */
static void closed_loop(const char *guid, const char *uri, int trace) {
    const double h = 0.01, w = 0.025, t_end = 30.0;
    fmi2CallbackFunctions cb = {logger, NULL, NULL, NULL, NULL};
    fmi2Component c = instantiate("loop", 1, guid, uri, &cb, 0, 0);
    CHECK(c != NULL);
    if (!c) return;
    CHECK(setup(c, 0, 0.0, 0.0, 1, t_end) == OK);
    CHECK(enter(c) == OK && exit_init(c) == OK);
    Unicycle leader = {2.0, 0.0, 1.57079632679489661923, 2.0 * w};
    Unicycle follower = {2.9, 0.3, 1.57079632679489661923, 2.0 * w};
    const fmi2ValueReference ins[] = {rel_x, rel_y, rel_vx, rel_vy, theta, v};
    const fmi2ValueReference outs[] = {a, omega, e_px, e_py, u1, u2};
    const int steps = (int)(t_end / h + 0.5);
    double first = NAN, last = NAN;
    int ok = 1;
    for (int k = 0; k < steps && ok; k++) {
        double sl, cl, sf, cf;
        plant_sin_cos(leader.theta, &sl, &cl);
        plant_sin_cos(follower.theta, &sf, &cf);
        double in[6] = {follower.x - leader.x, follower.y - leader.y,
                        follower.v * cf - leader.v * cl, follower.v * sf - leader.v * sl,
                        follower.theta, follower.v};
        double out[6];
        int lim = -1;
        ok = set_real(c, ins, 6, in) == OK && get_real(c, outs, 6, out) == OK &&
             get_integer(c, &limited, 1, &lim) == OK;
        CHECK(ok);
        if (!ok) break;
        double ep = sqrt(out[2] * out[2] + out[3] * out[3]);
        if (k == 0) first = ep;
        last = ep;
        if (trace) {
            printf("trace %d", k);
            for (int i = 0; i < 6; i++) printf(" %016" PRIx64, bits_of(in[i]));
            for (int i = 0; i < 6; i++) printf(" %016" PRIx64, bits_of(out[i]));
            printf(" %d\n", lim);
        }
        follower = rk4(follower, out[0], out[1], h);
        leader = rk4(leader, 0.0, w, h);
        ok = do_step(c, k * h, h, 1) == OK;
        CHECK(ok);
    }
    CHECK(first > 0.5);
    CHECK(last < 2e-4);
    printf("importer: closed loop, ||e_p|| %.6e m at t = 0, %.6e m at t = %g s\n", first, last,
           t_end - h);
    CHECK(terminate(c) == OK);
    free_instance(c);
}

int main(int argc, char **argv) {
    const char *dir = NULL, *folder = PLATFORM_FOLDER;
    int trace = 0, rooted = 0;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--binaries") && i + 1 < argc) folder = argv[++i];
        else if (!strcmp(argv[i], "--trace")) trace = 1;
        else if (!strcmp(argv[i], "--uri") && i + 1 < argc && !strcmp(argv[i + 1], "rooted"))
            rooted = 1, i++;
        else if (argv[i][0] != '-' && !dir) dir = argv[i];
        else {
            fprintf(stderr, "importer: unknown argument `%s`\n"
                            "usage: importer FMU_DIR [--binaries FOLDER] [--trace] [--uri rooted]\n",
                    argv[i]);
            return 100;
        }
    }
    if (!dir) {
        fprintf(stderr, "usage: importer FMU_DIR [--binaries FOLDER] [--trace] [--uri rooted]\n");
        return 100;
    }
    char path[4096], uri[4200], guid[64] = {0};
    snprintf(path, sizeof path, "%s/modelDescription.xml", dir);
    char *xml = slurp(path);
    if (!xml) { fprintf(stderr, "importer: cannot read %s\n", path); return 100; }
    const char *g = strstr(xml, "guid=\"");
    if (!g) { fprintf(stderr, "importer: no guid in %s\n", path); return 100; }
    g += strlen("guid=\"");
    size_t glen = (size_t)(strchr(g, '"') - g);
    memcpy(guid, g, glen < sizeof guid - 1 ? glen : sizeof guid - 1);
    load_value_references(xml);
    free(xml);
    resource_uri(dir, rooted, uri, sizeof uri);
    snprintf(path, sizeof path, "%s/binaries/%s/FormationFollower%s", dir, folder, LIBRARY_SUFFIX);

    Library lib = library_open(path);
    if (!lib) { fprintf(stderr, "importer: cannot load %s: %s\n", path, library_error()); return 100; }
    load_functions(lib);
    printf("importer: %s, resources at %s\n", path, uri);
    misuse_catalogue(guid, uri);
    closed_loop(guid, uri, trace);
    library_close(lib);
    printf("importer: %d checks, %d failed, %d log messages\n", checks, failures, messages);
    return failures;
}
