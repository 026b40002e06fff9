/*
 * A C program that uses Achilles the way a C user would: through the official
 * FMI 2.0 headers (tests/fixtures/fmi2/fmi2Functions.h) and include/achilles.h
 * alone, compiled by achilles/tests/c_header.rs with `cc -Wall -Werror -std=c99`.
 *
 *   c_header LIBRARY
 *
 * dlopens LIBRARY (Achilles.so), instantiates it with ACHILLES_GUID, sets
 * parameters and inputs by the header's value-reference and enumeration
 * defines, steps, and checks the outputs against closed forms:
 *
 * - force drive, linear tendon: the tendon elongation is F / k1 at once, and
 *   the muscle elongation x2(t) = F / k2 (1 - exp(-k2 t / b)) (docs/model.md
 *   Eqn 4.10 with F_CE = 0, which the linear step integrates exactly);
 * - inverse-dynamics drive, a static foot without gravity: a vertical ground
 *   reaction Fy at dx ahead of the ankle needs the muscle moment M = -dx Fy,
 *   carried by the tendon as F_AT = -M / r with the fixed lever r (§2).
 *
 * Then, with the instance freed, calls with it (and a second fmi2FreeInstance)
 * and with pointers that never were instances must return fmi2Error and call
 * nothing of ours (the logger of a freed instance need not be valid any more).
 * Run under valgrind, this also shows that no freed memory is read.
 *
 * Prints one line per value read; exits 0 when everything holds, 1 otherwise.
 */
#define _POSIX_C_SOURCE 200809L

#include <dlfcn.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "achilles.h"

static int failures = 0;

#define CHECK(condition, ...)                                                  \
    do {                                                                       \
        if (!(condition)) {                                                    \
            fprintf(stderr, "c_header.c:%d: ", __LINE__);                      \
            fprintf(stderr, __VA_ARGS__);                                      \
            fputc('\n', stderr);                                               \
            failures++;                                                        \
        }                                                                      \
    } while (0)

/* What the FMU logged, and how many errors. */
typedef struct {
    char last[1024];
    int errors;
} Log;

static void logger(fmi2ComponentEnvironment environment, fmi2String instance,
                   fmi2Status status, fmi2String category, fmi2String format, ...) {
    Log *log = (Log *)environment;
    va_list args;
    va_start(args, format);
    vsnprintf(log->last, sizeof log->last, format, args);
    va_end(args);
    if (status >= fmi2Error) {
        log->errors++;
    }
    printf("log [%s] %s: %s\n", category, instance, log->last);
}

typedef struct {
    fmi2InstantiateTYPE *instantiate;
    fmi2FreeInstanceTYPE *free_instance;
    fmi2SetupExperimentTYPE *setup_experiment;
    fmi2EnterInitializationModeTYPE *enter_initialization_mode;
    fmi2ExitInitializationModeTYPE *exit_initialization_mode;
    fmi2SetRealTYPE *set_real;
    fmi2SetIntegerTYPE *set_integer;
    fmi2GetRealTYPE *get_real;
    fmi2GetIntegerTYPE *get_integer;
    fmi2DoStepTYPE *do_step;
    fmi2TerminateTYPE *terminate;
} Api;

static void *symbol(void *library, const char *name) {
    void *f = dlsym(library, name);
    if (f == NULL) {
        fprintf(stderr, "c_header.c: %s not found: %s\n", name, dlerror());
        exit(1);
    }
    return f;
}

static Log log_of_instance;
static fmi2CallbackFunctions callbacks = {logger, NULL, NULL, NULL, &log_of_instance};

static fmi2Component instantiate(const Api *fmi, const char *name) {
    fmi2Component c = fmi->instantiate(name, fmi2CoSimulation, ACHILLES_GUID, NULL,
                                       &callbacks, fmi2False, fmi2False);
    if (c == NULL) {
        fprintf(stderr, "c_header.c: fmi2Instantiate with ACHILLES_GUID failed\n");
        exit(1);
    }
    return c;
}

static void set_real(const Api *fmi, fmi2Component c, fmi2ValueReference vr, fmi2Real value) {
    CHECK(fmi->set_real(c, &vr, 1, &value) == fmi2OK, "fmi2SetReal(vr %u, %g)", vr, value);
}

static void set_integer(const Api *fmi, fmi2Component c, fmi2ValueReference vr, fmi2Integer value) {
    CHECK(fmi->set_integer(c, &vr, 1, &value) == fmi2OK, "fmi2SetInteger(vr %u, %d)", vr, value);
}

static fmi2Real get_real(const Api *fmi, fmi2Component c, fmi2ValueReference vr, const char *name) {
    fmi2Real value = NAN;
    CHECK(fmi->get_real(c, &vr, 1, &value) == fmi2OK, "fmi2GetReal(%s)", name);
    printf("%s = %.17g\n", name, value);
    return value;
}

/* |got - expected| <= tolerance * max(1, |expected|) */
static void close_to(const char *what, double got, double expected, double tolerance) {
    double scale = fabs(expected) > 1.0 ? fabs(expected) : 1.0;
    CHECK(fabs(got - expected) <= tolerance * scale, "%s = %.17g, expected %.17g", what, got,
          expected);
}

static void initialize(const Api *fmi, fmi2Component c) {
    CHECK(fmi->setup_experiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0) == fmi2OK,
          "fmi2SetupExperiment");
    CHECK(fmi->enter_initialization_mode(c) == fmi2OK, "fmi2EnterInitializationMode");
}

static void run(const Api *fmi, fmi2Component c, int steps, double h) {
    CHECK(fmi->exit_initialization_mode(c) == fmi2OK, "fmi2ExitInitializationMode");
    for (int i = 0; i < steps; i++) {
        CHECK(fmi->do_step(c, i * h, h, fmi2True) == fmi2OK, "fmi2DoStep %d", i);
    }
}

static void force_drive(const Api *fmi) {
    const double force = 500.0, k1 = 100e3, b = 13.5e3, k2 = 90e3, h = 1e-3;
    const int steps = 100;
    fmi2Component c = instantiate(fmi, "force");
    initialize(fmi, c);
    set_integer(fmi, c, ACHILLES_VR_DRIVE, ACHILLES_DRIVE_FORCE);
    set_integer(fmi, c, ACHILLES_VR_PRESET, ACHILLES_PRESET_CUSTOM);
    set_integer(fmi, c, ACHILLES_VR_TENDON_ALPHA, 1);
    set_real(fmi, c, ACHILLES_VR_TENDON_K1, k1);
    set_real(fmi, c, ACHILLES_VR_MUSCLE_B, b);
    set_real(fmi, c, ACHILLES_VR_MUSCLE_K2, k2);
    set_real(fmi, c, ACHILLES_VR_TENDON_FORCE_IN, force);
    run(fmi, c, steps, h);
    double t = steps * h;
    fmi2ValueReference vr = ACHILLES_VR_DRIVE;
    fmi2Integer drive = 0;
    CHECK(fmi->get_integer(c, &vr, 1, &drive) == fmi2OK && drive == ACHILLES_DRIVE_FORCE,
          "drive = %d, expected ACHILLES_DRIVE_FORCE", drive);
    close_to("tendon.force", get_real(fmi, c, ACHILLES_VR_TENDON_FORCE, "tendon.force"), force,
             1e-12);
    close_to("tendon.elongation",
             get_real(fmi, c, ACHILLES_VR_TENDON_ELONGATION, "tendon.elongation"), force / k1,
             1e-12);
    double x2 = force / k2 * (1.0 - exp(-k2 * t / b));
    close_to("muscle.elongation",
             get_real(fmi, c, ACHILLES_VR_MUSCLE_ELONGATION, "muscle.elongation"), x2, 1e-12);
    close_to("mtu.displacement",
             get_real(fmi, c, ACHILLES_VR_MTU_DISPLACEMENT, "mtu.displacement"), x2 + force / k1,
             1e-12);
    CHECK(fmi->terminate(c) == fmi2OK, "fmi2Terminate");
    fmi->free_instance(c);
}

static void inverse_dynamics_drive(const Api *fmi) {
    const double fy = 800.0, dx = 0.1, r = 0.05;
    fmi2Component c = instantiate(fmi, "inverse dynamics");
    initialize(fmi, c);
    set_integer(fmi, c, ACHILLES_VR_DRIVE, ACHILLES_DRIVE_INVERSE_DYNAMICS);
    set_integer(fmi, c, ACHILLES_VR_ANTHROPOMETRY, ACHILLES_ANTHROPOMETRY_EXPLICIT);
    set_integer(fmi, c, ACHILLES_VR_TENDON_LEVER, ACHILLES_LEVER_FIXED);
    set_real(fmi, c, ACHILLES_VR_TENDON_MOMENT_ARM, r);
    set_real(fmi, c, ACHILLES_VR_GRAVITY, 0.0);
    set_real(fmi, c, ACHILLES_VR_GRF_Y, fy);
    set_real(fmi, c, ACHILLES_VR_COP_X, dx);
    run(fmi, c, 10, 1e-3);
    close_to("ankle.moment", get_real(fmi, c, ACHILLES_VR_ANKLE_MOMENT, "ankle.moment"), -dx * fy,
             1e-12);
    close_to("tendon.force", get_real(fmi, c, ACHILLES_VR_TENDON_FORCE, "tendon.force"),
             dx * fy / r, 1e-12);
    close_to("tendon.leverArm", get_real(fmi, c, ACHILLES_VR_TENDON_LEVER_ARM, "tendon.leverArm"),
             r, 1e-15);
    fmi->free_instance(c);
}

/* Pointers that are no live instance: refused with fmi2Error, never used. */
static void stale_and_foreign_pointers(const Api *fmi) {
    fmi2Component c = instantiate(fmi, "freed");
    fmi->free_instance(c);
    log_of_instance.errors = 0;
    CHECK(fmi->do_step(c, 0.0, 1e-3, fmi2True) == fmi2Error, "fmi2DoStep after fmi2FreeInstance");
    CHECK(log_of_instance.errors == 0, "the freed instance's logger was called (%s)",
          log_of_instance.last);
    fmi2ValueReference vr = ACHILLES_VR_TENDON_FORCE;
    fmi2Real value = 0.0;
    CHECK(fmi->get_real(c, &vr, 1, &value) == fmi2Error, "fmi2GetReal after fmi2FreeInstance");
    fmi->free_instance(c); /* a double free: refused */
    CHECK(log_of_instance.errors == 0, "%d messages to a freed instance's logger",
          log_of_instance.errors);

    /* never instances: a block of the program's own, inside it, and a made-up address */
    unsigned char *block = malloc(4096);
    CHECK(block != NULL, "malloc");
    if (block == NULL) {
        return;
    }
    memset(block, 0xA5, 4096);
    fmi2Component foreign[] = {block, block + 3, (fmi2Component)(size_t)0x10000};
    for (size_t i = 0; i < sizeof foreign / sizeof foreign[0]; i++) {
        CHECK(fmi->do_step(foreign[i], 0.0, 1e-3, fmi2True) == fmi2Error, "fmi2DoStep(%p)",
              foreign[i]);
        CHECK(fmi->terminate(foreign[i]) == fmi2Error, "fmi2Terminate(%p)", foreign[i]);
        fmi->free_instance(foreign[i]);
    }
    for (size_t i = 0; i < 4096; i++) {
        CHECK(block[i] == 0xA5, "byte %zu of a foreign block was written", i);
        if (block[i] != 0xA5) {
            break;
        }
    }
    free(block);
}

int main(int argc, char **argv) {
    if (argc != 2) {
        fprintf(stderr, "usage: c_header LIBRARY\n");
        return 2;
    }
    void *library = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (library == NULL) {
        fprintf(stderr, "c_header.c: dlopen %s: %s\n", argv[1], dlerror());
        return 1;
    }
    /* (object to function pointer: POSIX guarantees dlsym's result converts) */
    Api fmi;
    *(void **)&fmi.instantiate = symbol(library, "fmi2Instantiate");
    *(void **)&fmi.free_instance = symbol(library, "fmi2FreeInstance");
    *(void **)&fmi.setup_experiment = symbol(library, "fmi2SetupExperiment");
    *(void **)&fmi.enter_initialization_mode = symbol(library, "fmi2EnterInitializationMode");
    *(void **)&fmi.exit_initialization_mode = symbol(library, "fmi2ExitInitializationMode");
    *(void **)&fmi.set_real = symbol(library, "fmi2SetReal");
    *(void **)&fmi.set_integer = symbol(library, "fmi2SetInteger");
    *(void **)&fmi.get_real = symbol(library, "fmi2GetReal");
    *(void **)&fmi.get_integer = symbol(library, "fmi2GetInteger");
    *(void **)&fmi.do_step = symbol(library, "fmi2DoStep");
    *(void **)&fmi.terminate = symbol(library, "fmi2Terminate");

    force_drive(&fmi);
    inverse_dynamics_drive(&fmi);
    stale_and_foreign_pointers(&fmi);
    printf("model exchange: %d state(s), %d event indicator(s)\n",
           ACHILLES_NUMBER_OF_CONTINUOUS_STATES, ACHILLES_NUMBER_OF_EVENT_INDICATORS);

    dlclose(library);
    if (failures > 0) {
        fprintf(stderr, "c_header.c: %d check(s) failed\n", failures);
        return 1;
    }
    printf("ok\n");
    return 0;
}
