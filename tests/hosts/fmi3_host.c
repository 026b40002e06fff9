/*
 * A plain C FMI 3.0 host, built twice from this one file for the wine tests of the FMI 3.0
 * FMUs (fmu/tests/windows.rs, through tests/support/src/wine3.rs): with MinGW-w64's
 * x86_64-w64-mingw32-gcc it loads binaries/x86_64-windows/<id>.dll with LoadLibraryA and
 * runs under wine64, with the system's cc it loads binaries/x86_64-linux/<id>.so with
 * dlopen; both against the FMI 3.0 headers of tests/fixtures/fmi3. Given the same
 * arguments, the two print the same records when the two builds of the FMU compute the same.
 *
 *   fmi3_host LIBRARY TOKEN RESOURCE_PATH [ARG ...]
 *
 * LIBRARY is the DLL or .so, TOKEN modelDescription.xml's instantiationToken,
 * RESOURCE_PATH the FMU's resources folder with its trailing separator. ARGs, value
 * references by number:
 *   f64:VR=V i32:VR=V i64:VR=V   a Float64, Int32 or Int64 (an Enumeration) set in
 *                                Initialization Mode, in both instances
 *   at@K:VR=V    a Float64 input of the Co-Simulation instance set to V at the
 *                communication point K*h (after its record is printed), then held
 *   out:VR       a Float64 printed in every record
 *   h=H steps=N  the Co-Simulation step and number of steps
 *   me.h=H me.steps=N  the explicit Euler step and number of steps of the Model Exchange
 *                instance (me.steps=0, the default, instantiates none)
 *
 * It prints, one record a line, each value with 17 significant digits:
 *   version V                    fmi3GetVersion
 *   log STATUS CATEGORY MESSAGE  every message of the FMU's logger
 *   cs t=T VR=V ...              after fmi3ExitInitializationMode and every fmi3DoStep
 *   me t=T x0=X dx0=D ... VR=V ...  every Euler point: the states, the derivatives, the outputs
 *   done                         everything passed
 * Exit status: 0 all good, 2 an FMI call failed, 4 usage or loading problem.
 */
#ifdef _WIN32
#define __USE_MINGW_ANSI_STDIO 1 /* C99 printf: 17 significant digits */
#include <windows.h>
#else
#include <dlfcn.h>
#endif

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi3FunctionTypes.h"

#ifdef _WIN32
static HMODULE library;
static void *symbol(const char *name) { return (void *)GetProcAddress(library, name); }
static int open_library(const char *path) { return (library = LoadLibraryA(path)) != NULL; }
#else
static void *library;
static void *symbol(const char *name) { return dlsym(library, name); }
static int open_library(const char *path) {
    return (library = dlopen(path, RTLD_NOW | RTLD_LOCAL)) != NULL;
}
#endif

static void *need(const char *name) {
    void *f = symbol(name);
    if (f == NULL) {
        printf("fmi3_host: %s is not exported\n", name);
        exit(4);
    }
    return f;
}
#define NEED(name) name##TYPE *name = (name##TYPE *)need(#name)

#define MAX_ARGS 256
#define MAX_X 8
struct set {
    char kind; /* 'f' Float64, 'i' Int32, 'l' Int64 */
    long step; /* at@K, or -1 */
    fmi3ValueReference vr;
    double value;
};
static struct set sets[MAX_ARGS];
static int n_sets;
static fmi3ValueReference outputs[MAX_ARGS];
static int n_outputs;
static double h = 0.01, me_h = 0.001;
static long steps = 10, me_steps = 0;

static void usage(const char *why) {
    printf("fmi3_host: %s\nusage: fmi3_host LIBRARY TOKEN RESOURCE_PATH [f64:VR=V i32:VR=V "
           "i64:VR=V at@K:VR=V out:VR h=H steps=N me.h=H me.steps=N ...]\n",
           why);
    exit(4);
}

static fmi3ValueReference value_reference(const char *text) {
    char *end = NULL;
    unsigned long vr = strtoul(text, &end, 10);
    if (end == text || (*end != '\0' && *end != '=')) {
        usage(text);
    }
    return (fmi3ValueReference)vr;
}

static void parse(char *arg) {
    if (strncmp(arg, "out:", 4) == 0 && n_outputs < MAX_ARGS) {
        outputs[n_outputs++] = value_reference(arg + 4);
        return;
    }
    char *eq = strchr(arg, '=');
    char *end = NULL;
    double number = eq ? strtod(eq + 1, &end) : 0.0;
    if (eq == NULL || end == eq + 1 || *end != '\0') {
        usage(arg);
    }
    *eq = '\0';
    if (strcmp(arg, "h") == 0) {
        h = number;
    } else if (strcmp(arg, "steps") == 0) {
        steps = (long)number;
    } else if (strcmp(arg, "me.h") == 0) {
        me_h = number;
    } else if (strcmp(arg, "me.steps") == 0) {
        me_steps = (long)number;
    } else if (n_sets < MAX_ARGS && (strncmp(arg, "f64:", 4) == 0 ||
                                     strncmp(arg, "i32:", 4) == 0 ||
                                     strncmp(arg, "i64:", 4) == 0)) {
        char kind = arg[0] == 'f' ? 'f' : arg[1] == '3' ? 'i' : 'l';
        sets[n_sets++] = (struct set){kind, -1, value_reference(arg + 4), number};
    } else if (n_sets < MAX_ARGS && strncmp(arg, "at@", 3) == 0) {
        char *colon = NULL;
        long step = strtol(arg + 3, &colon, 10);
        if (colon == arg + 3 || *colon != ':' || step < 0) {
            usage(arg);
        }
        sets[n_sets++] = (struct set){'f', step, value_reference(colon + 1), number};
    } else {
        usage(arg);
    }
}

static const char *status_name(fmi3Status s) {
    static const char *names[] = {"OK", "Warning", "Discard", "Error", "Fatal"};
    return (unsigned)s < 5 ? names[s] : "?";
}

static void logger(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category,
                   fmi3String message) {
    (void)env;
    printf("log %s %s %s\n", status_name(status), category ? category : "", message);
}

static void check(fmi3Status status, const char *call) {
    if (status != fmi3OK) {
        printf("fmi3_host: %s returned %s\n", call, status_name(status));
        exit(2);
    }
}
#define CHECK(call) check(call, #call)

/* Sets every value of `sets` that is set at `step` (-1: the Initialization Mode ones). */
static void set_values(fmi3Instance instance, long step) {
    NEED(fmi3SetFloat64);
    NEED(fmi3SetInt32);
    NEED(fmi3SetInt64);
    for (int i = 0; i < n_sets; i++) {
        struct set *s = &sets[i];
        if (s->step != step) {
            continue;
        }
        if (s->kind == 'f') {
            CHECK(fmi3SetFloat64(instance, &s->vr, 1, &s->value, 1));
        } else if (s->kind == 'i') {
            fmi3Int32 v = (fmi3Int32)s->value;
            CHECK(fmi3SetInt32(instance, &s->vr, 1, &v, 1));
        } else {
            fmi3Int64 v = (fmi3Int64)s->value;
            CHECK(fmi3SetInt64(instance, &s->vr, 1, &v, 1));
        }
    }
}

static void print_outputs(fmi3Instance instance) {
    NEED(fmi3GetFloat64);
    for (int i = 0; i < n_outputs; i++) {
        double v = 0.0;
        CHECK(fmi3GetFloat64(instance, &outputs[i], 1, &v, 1));
        printf(" %u=%.17g", (unsigned)outputs[i], v);
    }
    printf("\n");
}

static void initialize(fmi3Instance instance) {
    NEED(fmi3EnterInitializationMode);
    NEED(fmi3ExitInitializationMode);
    CHECK(fmi3EnterInitializationMode(instance, fmi3False, 0.0, 0.0, fmi3False, 0.0));
    set_values(instance, -1);
    set_values(instance, 0);
    CHECK(fmi3ExitInitializationMode(instance));
}

static void co_simulation(const char *token, const char *resources) {
    NEED(fmi3InstantiateCoSimulation);
    NEED(fmi3DoStep);
    NEED(fmi3Terminate);
    NEED(fmi3FreeInstance);
    fmi3Instance cs = fmi3InstantiateCoSimulation("cs", token, resources, fmi3False, fmi3True,
                                                  fmi3False, fmi3False, NULL, 0, NULL, logger,
                                                  NULL);
    if (cs == NULL) {
        printf("fmi3_host: fmi3InstantiateCoSimulation returned NULL\n");
        exit(2);
    }
    initialize(cs);
    for (long k = 0;; k++) {
        printf("cs t=%.17g", (double)k * h);
        print_outputs(cs);
        if (k == steps) {
            break;
        }
        if (k > 0) {
            set_values(cs, k);
        }
        fmi3Boolean event = fmi3False, terminate = fmi3False, early = fmi3False;
        fmi3Float64 last = 0.0;
        CHECK(fmi3DoStep(cs, (double)k * h, h, fmi3True, &event, &terminate, &early, &last));
    }
    CHECK(fmi3Terminate(cs));
    fmi3FreeInstance(cs);
}

static void model_exchange(const char *token, const char *resources) {
    NEED(fmi3InstantiateModelExchange);
    NEED(fmi3EnterContinuousTimeMode);
    NEED(fmi3GetNumberOfContinuousStates);
    NEED(fmi3GetContinuousStates);
    NEED(fmi3SetContinuousStates);
    NEED(fmi3GetContinuousStateDerivatives);
    NEED(fmi3SetTime);
    NEED(fmi3Terminate);
    NEED(fmi3FreeInstance);
    fmi3Instance me =
        fmi3InstantiateModelExchange("me", token, resources, fmi3False, fmi3True, NULL, logger);
    if (me == NULL) {
        printf("fmi3_host: fmi3InstantiateModelExchange returned NULL\n");
        exit(2);
    }
    initialize(me);
    CHECK(fmi3EnterContinuousTimeMode(me));
    size_t nx = 0;
    CHECK(fmi3GetNumberOfContinuousStates(me, &nx));
    if (nx > MAX_X) {
        usage("more than 8 continuous states");
    }
    double x[MAX_X] = {0}, dx[MAX_X] = {0};
    CHECK(fmi3GetContinuousStates(me, x, nx));
    for (long k = 0; k <= me_steps; k++) {
        CHECK(fmi3SetTime(me, (double)k * me_h));
        CHECK(fmi3SetContinuousStates(me, x, nx));
        CHECK(fmi3GetContinuousStateDerivatives(me, dx, nx));
        printf("me t=%.17g", (double)k * me_h);
        for (size_t i = 0; i < nx; i++) {
            printf(" x%zu=%.17g dx%zu=%.17g", i, x[i], i, dx[i]);
        }
        print_outputs(me);
        for (size_t i = 0; i < nx; i++) {
            x[i] += me_h * dx[i];
        }
    }
    CHECK(fmi3Terminate(me));
    fmi3FreeInstance(me);
}

int main(int argc, char **argv) {
    if (argc < 4) {
        usage("too few arguments");
    }
    for (int i = 4; i < argc; i++) {
        parse(argv[i]);
    }
    if (!open_library(argv[1])) {
        printf("fmi3_host: cannot load %s\n", argv[1]);
        return 4;
    }
    NEED(fmi3GetVersion);
    printf("version %s\n", fmi3GetVersion());
    co_simulation(argv[2], argv[3]);
    if (me_steps > 0) {
        model_exchange(argv[2], argv[3]);
    }
    printf("done\n");
    return 0;
}
