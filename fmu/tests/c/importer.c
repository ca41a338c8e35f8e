/* A small C importer of the packed FMU for valgrind (`make memcheck`): it dlopens the FMU's
 * binary from an unzipped FMU directory and runs the misuse catalogue of
 * tests/fmu/test_misuse.py in C (null callbacks, wrong GUID, calls in the wrong state, a freed
 * instance, bad value references, NaN inputs, doStep arguments, FMU state round trips and
 * corrupted states), then frees everything and dlcloses the library. Exit status: the number of
 * failed checks (0 = all passed); valgrind's --error-exitcode catches memory errors on top.
 *
 * Usage: importer FMU_DIR   (FMU_DIR holds modelDescription.xml, binaries/, resources/) */
#include <dlfcn.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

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

static void *sym(void *lib, const char *name) {
    void *f = dlsym(lib, name);
    if (!f) {
        fprintf(stderr, "importer: %s not exported: %s\n", name, dlerror());
        exit(100);
    }
    return f;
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

int main(int argc, char **argv) {
    if (argc != 2) {
        fprintf(stderr, "usage: importer FMU_DIR\n");
        return 100;
    }
    char path[4096], uri[4200], guid[64] = {0};
    snprintf(path, sizeof path, "%s/modelDescription.xml", argv[1]);
    char *xml = slurp(path);
    if (!xml) { fprintf(stderr, "importer: cannot read %s\n", path); return 100; }
    const char *g = strstr(xml, "guid=\"");
    if (!g) { fprintf(stderr, "importer: no guid in %s\n", path); return 100; }
    g += strlen("guid=\"");
    size_t glen = (size_t)(strchr(g, '"') - g);
    memcpy(guid, g, glen < sizeof guid - 1 ? glen : sizeof guid - 1);
    snprintf(path, sizeof path, "%s/binaries/linux64/FormationFollower.so", argv[1]);
    snprintf(uri, sizeof uri, "file://%s/resources", argv[1]);

    void *lib = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!lib) { fprintf(stderr, "importer: dlopen %s: %s\n", path, dlerror()); return 100; }
    Instantiate instantiate = (Instantiate)sym(lib, "fmi2Instantiate");
    FreeInstance free_instance = (FreeInstance)sym(lib, "fmi2FreeInstance");
    SetupExperiment setup = (SetupExperiment)sym(lib, "fmi2SetupExperiment");
    OneArg enter = (OneArg)sym(lib, "fmi2EnterInitializationMode");
    OneArg exit_init = (OneArg)sym(lib, "fmi2ExitInitializationMode");
    OneArg terminate = (OneArg)sym(lib, "fmi2Terminate");
    OneArg reset = (OneArg)sym(lib, "fmi2Reset");
    OneArg cancel = (OneArg)sym(lib, "fmi2CancelStep");
    GetReal get_real = (GetReal)sym(lib, "fmi2GetReal");
    SetReal set_real = (SetReal)sym(lib, "fmi2SetReal");
    GetInteger get_integer = (GetInteger)sym(lib, "fmi2GetInteger");
    DoStep do_step = (DoStep)sym(lib, "fmi2DoStep");
    GetState get_state = (GetState)sym(lib, "fmi2GetFMUstate");
    SetState set_state = (SetState)sym(lib, "fmi2SetFMUstate");
    GetState free_state = (GetState)sym(lib, "fmi2FreeFMUstate");
    StateSize state_size = (StateSize)sym(lib, "fmi2SerializedFMUstateSize");
    Serialize serialize = (Serialize)sym(lib, "fmi2SerializeFMUstate");
    Deserialize deserialize = (Deserialize)sym(lib, "fmi2DeSerializeFMUstate");
    DirDeriv dir_deriv = (DirDeriv)sym(lib, "fmi2GetDirectionalDerivative");
    SetDebugLogging debug_logging = (SetDebugLogging)sym(lib, "fmi2SetDebugLogging");
    GetRealStatus real_status = (GetRealStatus)sym(lib, "fmi2GetRealStatus");

    const fmi2ValueReference rel_x = vr_of(xml, "rel_x"), v = vr_of(xml, "v");
    const fmi2ValueReference v_min = vr_of(xml, "v_min"), k11 = vr_of(xml, "K[1,1]");
    const fmi2ValueReference a = vr_of(xml, "a"), omega = vr_of(xml, "omega");
    const fmi2ValueReference limited = vr_of(xml, "limited");
    free(xml);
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
    if (!c) return 100;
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

    dlclose(lib);
    printf("importer: %d checks, %d failed, %d log messages\n", checks, failures, messages);
    return failures;
}
