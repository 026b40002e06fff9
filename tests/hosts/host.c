/*
 * A plain C FMI 2.0 host for achilles/tests/memory.rs: dlopens the Achilles library
 * and runs many complete instance lifecycles, in Co-Simulation and in Model
 * Exchange, as a long-running simulation tool would, so that valgrind can
 * check every allocation the FMU makes is freed and no memory error happens.
 *
 *   host LIBRARY GUID INSTANCES STEPS MODE [name=vr ...] [:nx=N :ni=N :state=vr :derivative=vr]
 *
 * Every instance: fmi2Instantiate (with a logger written here, formatting with
 * vsnprintf), parameters, fmi2SetupExperiment, initialization, STEPS steps of
 * h = 1 ms reading the outputs after each, an FMU state saved, serialized,
 * deserialized and restored once, fmi2Terminate, fmi2FreeInstance. Every
 * fourth instance runs the inverse-dynamics drive (drive = 3) with a stance
 * of ground reaction force and a moving centre of pressure; the others the
 * force drive with a changing tendon.forceIn. Every tenth instance logs
 * everything.
 *
 * Every third instance (k % 3 == 2) is a Model Exchange instance, the others
 * Co-Simulation (fmi2DoStep; some with input derivatives). The Model Exchange
 * host is a fixed-step solver as a simple tool has one: after initialization
 * the event iteration (fmi2NewDiscreteStates) and fmi2EnterContinuousTimeMode,
 * then STEPS steps of explicit Euler or (every other dozen instances) classical
 * Runge-Kutta, each evaluation point given by fmi2SetTime, fmi2SetReal of the
 * inputs at that time and fmi2SetContinuousStates, then fmi2GetDerivatives;
 * at the end of each step the event indicators, fmi2CompletedIntegratorStep
 * and the outputs (the state and its derivative among them must be the ones
 * the solver has). Where an event indicator changes sign (the force drive's
 * tendon.forceIn dips below zero here, the tendon going slack): fmi2EnterEventMode,
 * the event iteration, fmi2EnterContinuousTimeMode. The FMU state is saved
 * (and serialized, deserialized) at step 50, and restored at step 60 to take
 * steps 50 to 60 again: they must give the same states. The nominals of the
 * states are read once.
 *
 * MODE "measure" (a native run) then checks that memory does not grow: the
 * heap in use (mallinfo2) after the last instance equals that after the first
 * of each interface (one-time initializations aside, nothing stays behind per
 * instance), and on one more instance of each interface the heap in use and
 * the resident set (/proc/self/statm) after 100 steps equal those after STEPS
 * steps. Run it with glibc's per-thread cache off
 * (GLIBC_TUNABLES=glibc.malloc.tcache_count=0), whose cached free blocks
 * mallinfo2 counts as in use. MODE "valgrind" skips these checks: valgrind
 * replaces malloc and its own memory is in the resident set; there valgrind's
 * leak check is the measure. MODE "leak" is "valgrind" plus 64 bytes
 * deliberately lost, to show that the leak check sees a leak.
 *
 * The value references, the numbers of continuous states and event
 * indicators and the value references of the states and their derivatives
 * come from the command line (the test reads them from modelDescription.xml).
 * Exit status: 0 all good, 2 an FMI call or output was wrong, 3 memory grew,
 * 4 usage or loading problem.
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <malloc.h>
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* the FMI 2.0.1 standard headers (tests/fixtures/fmi2) */
#include "fmi2FunctionTypes.h"

static struct {
    fmi2InstantiateTYPE *instantiate;
    fmi2FreeInstanceTYPE *free_instance;
    fmi2SetDebugLoggingTYPE *set_debug_logging;
    fmi2SetupExperimentTYPE *setup_experiment;
    fmi2EnterInitializationModeTYPE *enter_initialization_mode;
    fmi2ExitInitializationModeTYPE *exit_initialization_mode;
    fmi2TerminateTYPE *terminate;
    fmi2GetRealTYPE *get_real;
    fmi2SetRealTYPE *set_real;
    fmi2SetIntegerTYPE *set_integer;
    fmi2GetFMUstateTYPE *get_fmu_state;
    fmi2SetFMUstateTYPE *set_fmu_state;
    fmi2FreeFMUstateTYPE *free_fmu_state;
    fmi2SerializedFMUstateSizeTYPE *serialized_fmu_state_size;
    fmi2SerializeFMUstateTYPE *serialize_fmu_state;
    fmi2DeSerializeFMUstateTYPE *deserialize_fmu_state;
    /* Co-Simulation */
    fmi2SetRealInputDerivativesTYPE *set_real_input_derivatives;
    fmi2DoStepTYPE *do_step;
    fmi2GetRealStatusTYPE *get_real_status;
    /* Model Exchange */
    fmi2EnterEventModeTYPE *enter_event_mode;
    fmi2NewDiscreteStatesTYPE *new_discrete_states;
    fmi2EnterContinuousTimeModeTYPE *enter_continuous_time_mode;
    fmi2CompletedIntegratorStepTYPE *completed_integrator_step;
    fmi2SetTimeTYPE *set_time;
    fmi2SetContinuousStatesTYPE *set_continuous_states;
    fmi2GetDerivativesTYPE *get_derivatives;
    fmi2GetEventIndicatorsTYPE *get_event_indicators;
    fmi2GetContinuousStatesTYPE *get_continuous_states;
    fmi2GetNominalsOfContinuousStatesTYPE *get_nominals_of_continuous_states;
} fmi;

/* ---- the logger: formats with vsnprintf, counts, shows errors */

struct environment {
    const char *name;
    unsigned long messages;
    unsigned long errors;
};

static void logger(fmi2ComponentEnvironment env, fmi2String instance, fmi2Status status,
                   fmi2String category, fmi2String format, ...) {
    struct environment *e = (struct environment *)env;
    char text[1024];
    va_list args;
    va_start(args, format);
    int n = vsnprintf(text, sizeof text, format ? format : "(NULL format)", args);
    va_end(args);
    if (n < 0) {
        snprintf(text, sizeof text, "(unformattable message)");
    }
    if (e != NULL) {
        e->messages++;
        if (status >= fmi2Error) {
            e->errors++;
        }
    }
    if (status >= fmi2Error) {
        fprintf(stderr, "[%s] %s: %s\n", instance ? instance : "?", category ? category : "?",
                text);
    }
}

/* ---- value references and sizes from the command line */

struct vr {
    const char *name;
    fmi2ValueReference vr;
};
#define MAX_VRS 256
static struct vr vrs[MAX_VRS];
static int n_vrs;

static fmi2ValueReference vr_of(const char *name) {
    for (int i = 0; i < n_vrs; i++) {
        if (strcmp(vrs[i].name, name) == 0) {
            return vrs[i].vr;
        }
    }
    fprintf(stderr, "host: no value reference given for %s\n", name);
    exit(4);
}

static const char *OUTPUTS[] = {
    "tendon.force",      "mtu.displacement", "muscle.elongation", "muscle.velocity",
    "tendon.elongation", "tendon.strain",    "tendon.length",     "muscle.length",
    "ankle.moment",      "ankle.force.x",    "ankle.force.y",     "tendon.leverArm",
};
#define N_OUTPUTS (sizeof OUTPUTS / sizeof OUTPUTS[0])
static fmi2ValueReference output_vrs[N_OUTPUTS];

/* Model Exchange: the continuous states and event indicators (:nx, :ni), the
   value references of the states (:state, in order) and of their derivatives
   (:derivative, in the same order) */
#define MAX_X 8
#define MAX_Z 8
static size_t nx, ni;
static fmi2ValueReference state_vrs[MAX_X], derivative_vrs[MAX_X];
static size_t n_state_vrs, n_derivative_vrs;

#define CHECK(call)                                                                              \
    do {                                                                                         \
        fmi2Status s_ = (call);                                                                  \
        if (s_ > fmi2Warning) {                                                                  \
            fprintf(stderr, "host: %s returned %d (instance %d, line %d)\n", #call, (int)s_, k, \
                    __LINE__);                                                                   \
            exit(2);                                                                             \
        }                                                                                        \
    } while (0)

#define FAIL(...)                                                                                \
    do {                                                                                         \
        fprintf(stderr, "host: " __VA_ARGS__);                                                   \
        fprintf(stderr, " (instance %d, line %d)\n", k, __LINE__);                               \
        exit(2);                                                                                 \
    } while (0)

static const char *guid;
static const double h = 1e-3;
/* Model Exchange: the events met (in the inverse-dynamics drive) and states restored */
static long events_total, events_inverse, restores;

/* Which instances run Model Exchange, the inverse-dynamics drive, Runge-Kutta. */
static int is_model_exchange(int k) { return k % 3 == 2; }
static int is_inverse(int k) { return k % 4 == 3; }
static int is_rk4(int k) { return (k / 12) % 2 == 1; }

/* The inputs at time t of instance k's trial. */
static void set_inputs(fmi2Component c, int k, double t) {
    if (is_inverse(k)) {
        /* a 0.6 s stance repeating: GRF up to 800 N, CoP from heel to toe */
        double phase = fmod(t, 1.0) / 0.6;
        double stance = phase < 1.0 ? sin(M_PI * phase) : 0.0;
        const fmi2ValueReference r[] = {vr_of("grf.x"), vr_of("grf.y"), vr_of("cop.x"),
                                        vr_of("cop.y"), vr_of("ankle.x"), vr_of("ankle.y"),
                                        vr_of("foot.angle")};
        const fmi2Real v[] = {60.0 * stance * cos(M_PI * phase),
                              800.0 * stance + 1e-3 * k,
                              -0.05 + 0.2 * (phase < 1.0 ? phase : 1.0),
                              0.0,
                              0.02 * phase,
                              0.08,
                              0.3 * sin(2 * M_PI * t)};
        CHECK(fmi.set_real(c, r, 7, v));
    } else {
        /* (Model Exchange: below zero a third of the time, the tendon slack) */
        double mean = is_model_exchange(k) ? 200.0 : 500.0;
        fmi2ValueReference r = vr_of("tendon.forceIn");
        fmi2Real force = mean + 400.0 * sin(2 * M_PI * (1.0 + 0.1 * (k % 7)) * t);
        CHECK(fmi.set_real(c, &r, 1, &force));
        if (k % 3 == 1) {
            fmi2Integer order = 1;
            fmi2Real rate = 400.0 * 2 * M_PI * cos(2 * M_PI * t);
            CHECK(fmi.set_real_input_derivatives(c, &r, 1, &order, &rate));
        }
    }
}

/* The resident set size (/proc/self/statm), read without allocating. */
static long resident_bytes(void) {
    char text[128];
    long pages = 0, resident = 0;
    FILE *statm = fopen("/proc/self/statm", "r");
    if (statm == NULL || fgets(text, sizeof text, statm) == NULL ||
        sscanf(text, "%ld %ld", &pages, &resident) != 2) {
        fprintf(stderr, "host: cannot read /proc/self/statm\n");
        exit(4);
    }
    fclose(statm);
    return resident * sysconf(_SC_PAGESIZE);
}

/* The memory probes of a "measure" run, at steps 100 and n (`heap` NULL: none). */
static void probe(long i, long n, long *heap, long *rss) {
    if (heap != NULL && (i + 1 == 100 || i + 1 == n)) {
        int at = i + 1 == 100 ? 0 : 1;
        rss[at] = resident_bytes();
        heap[at] = (long)mallinfo2().uordblks;
    }
}

/* The outputs, which must be finite. */
static void get_outputs(fmi2Component c, int k, double t, double y[N_OUTPUTS]) {
    CHECK(fmi.get_real(c, output_vrs, N_OUTPUTS, y));
    for (size_t j = 0; j < N_OUTPUTS; j++) {
        if (!isfinite(y[j])) {
            FAIL("%s = %g at t = %g", OUTPUTS[j], y[j], t);
        }
    }
}

/* An FMU state of c: saved, serialized, deserialized (the copy is returned),
   freed on even instances (odd ones leave it to fmi2FreeInstance). */
static fmi2FMUstate saved_and_copied(fmi2Component c, int k) {
    fmi2FMUstate saved = NULL, copy = NULL;
    size_t size = 0;
    CHECK(fmi.get_fmu_state(c, &saved));
    CHECK(fmi.serialized_fmu_state_size(c, saved, &size));
    fmi2Byte *bytes = malloc(size);
    if (bytes == NULL) {
        FAIL("malloc(%zu) failed", size);
    }
    CHECK(fmi.serialize_fmu_state(c, saved, bytes, size));
    CHECK(fmi.deserialize_fmu_state(c, bytes, size, &copy));
    free(bytes);
    if (k % 2 == 0) {
        CHECK(fmi.free_fmu_state(c, &saved));
    }
    return copy;
}

/* Instantiated as `type`, parameters set, initialized (inputs at t = 0). */
static fmi2Component initialized(int k, fmi2Type type, long n, int logging,
                                 fmi2CallbackFunctions *callbacks) {
    const char *name = ((struct environment *)callbacks->componentEnvironment)->name;
    fmi2Component c = fmi.instantiate(name, type, guid, NULL, callbacks, fmi2False,
                                      logging ? fmi2True : fmi2False);
    if (c == NULL) {
        FAIL("fmi2Instantiate(%s, %s) failed", name,
             type == fmi2ModelExchange ? "fmi2ModelExchange" : "fmi2CoSimulation");
    }
    if (logging) {
        CHECK(fmi.set_debug_logging(c, fmi2True, 0, NULL));
    }
    CHECK(fmi.setup_experiment(c, fmi2False, 0.0, 0.0, fmi2True, (double)n * h + 1.0));
    CHECK(fmi.enter_initialization_mode(c));
    {
        /* (Model Exchange instances vary tendon.alpha on their own: k % 3 is 2) */
        int alpha = type == fmi2ModelExchange ? 1 + (k / 3) % 3 : 1 + k % 3;
        const fmi2ValueReference r[] = {vr_of("drive"), vr_of("tendon.alpha"), vr_of("preset")};
        const fmi2Integer v[] = {is_inverse(k) ? 3 : 1, alpha, 1 + k % 21};
        CHECK(fmi.set_integer(c, r, 3, v));
        const fmi2ValueReference q[] = {vr_of("tendon.momentArm"), vr_of("muscle.restLength")};
        const fmi2Real w[] = {0.045 + 0.001 * (k % 10), 0.2 + 0.01 * (k % 7)};
        CHECK(fmi.set_real(c, q, 2, w));
    }
    set_inputs(c, k, 0.0);
    CHECK(fmi.exit_initialization_mode(c));
    return c;
}

static void finished(fmi2Component c, int k, const struct environment *env, int logging) {
    CHECK(fmi.terminate(c));
    fmi.free_instance(c);
    if (env->errors != 0 || (logging && env->messages == 0)) {
        FAIL("%s logged %lu errors, %lu messages", env->name, env->errors, env->messages);
    }
}

/* ---- Co-Simulation: one full lifecycle of instance k with `n` steps */
static void cs_lifecycle(int k, long n, long *heap, long *rss) {
    char name[32];
    snprintf(name, sizeof name, "host-%d", k);
    struct environment env = {name, 0, 0};
    fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, &env};
    int logging = k % 10 == 0 && heap == NULL;
    fmi2Component c = initialized(k, fmi2CoSimulation, n, logging, &callbacks);

    double y[N_OUTPUTS];
    for (long i = 0; i < n; i++) {
        double t = (double)i * h;
        set_inputs(c, k, t);
        CHECK(fmi.do_step(c, t, h, fmi2True));
        get_outputs(c, k, t + h, y);
        if (i == 50) {
            /* an FMU state: saved, serialized, deserialized, restored, freed
               (before the first memory probe: its one-time allocations, such
               as the instance's list of states, are not growth) */
            fmi2FMUstate copy = saved_and_copied(c, k);
            CHECK(fmi.set_fmu_state(c, copy));
            CHECK(fmi.free_fmu_state(c, &copy));
        }
        probe(i, n, heap, rss);
    }
    double last = 0.0;
    CHECK(fmi.get_real_status(c, fmi2LastSuccessfulTime, &last));
    if (fabs(last - (double)n * h) > 1e-9 * (double)n) {
        FAIL("lastSuccessfulTime = %g after %ld steps", last, n);
    }
    finished(c, k, &env, logging);
}

/* ---- Model Exchange */

/* One evaluation point of the solver: time, inputs at that time, states. */
static void at_point(fmi2Component c, int k, double t, const double x[]) {
    CHECK(fmi.set_time(c, t));
    set_inputs(c, k, t);
    CHECK(fmi.set_continuous_states(c, x, nx));
}

static void derivatives_at(fmi2Component c, int k, double t, const double x[], double dx[]) {
    at_point(c, k, t, x);
    CHECK(fmi.get_derivatives(c, dx, nx));
    for (size_t j = 0; j < nx; j++) {
        if (!isfinite(dx[j])) {
            FAIL("derivative %zu = %g at t = %g", j, dx[j], t);
        }
    }
}

/* The event iteration of Event Mode, then back to Continuous-Time Mode; the
   states are read again if the FMU changed them. */
static void event_iteration(fmi2Component c, int k, double x[]) {
    fmi2EventInfo info;
    int iterations = 0;
    do {
        memset(&info, 0, sizeof info);
        CHECK(fmi.new_discrete_states(c, &info));
        if (info.terminateSimulation) {
            FAIL("fmi2NewDiscreteStates asks to terminate the simulation");
        }
        if (++iterations > 100) {
            FAIL("the event iteration does not end");
        }
    } while (info.newDiscreteStatesNeeded);
    CHECK(fmi.enter_continuous_time_mode(c));
    if (info.valuesOfContinuousStatesChanged) {
        CHECK(fmi.get_continuous_states(c, x, nx));
    }
}

/* The outputs at the present point: finite, and the states and derivatives
   among them the solver's. */
static void me_outputs(fmi2Component c, int k, double t, const double x[], const double dx[]) {
    double y[N_OUTPUTS], s[MAX_X], d[MAX_X];
    get_outputs(c, k, t, y);
    CHECK(fmi.get_real(c, state_vrs, nx, s));
    CHECK(fmi.get_real(c, derivative_vrs, nx, d));
    for (size_t j = 0; j < nx; j++) {
        if (s[j] != x[j] || fabs(d[j] - dx[j]) > 1e-12 * (1.0 + fabs(dx[j]))) {
            FAIL("state %zu: fmi2GetReal gives %.17g (derivative %.17g), the solver has %.17g "
                 "(%.17g) at t = %g",
                 j, s[j], d[j], x[j], dx[j], t);
        }
    }
}

/* One full Model Exchange lifecycle of instance k with `n` steps. */
static void me_lifecycle(int k, long n, long *heap, long *rss) {
    char name[32];
    snprintf(name, sizeof name, "host-me-%d", k);
    struct environment env = {name, 0, 0};
    fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, &env};
    int logging = k % 10 == 0 && heap == NULL;
    int rk4 = is_rk4(k);
    fmi2Component c = initialized(k, fmi2ModelExchange, n, logging, &callbacks);

    double x[MAX_X], dx[MAX_X], z[MAX_Z], z_new[MAX_Z];
    CHECK(fmi.get_continuous_states(c, x, nx));
    event_iteration(c, k, x);
    {
        double nominals[MAX_X];
        CHECK(fmi.get_nominals_of_continuous_states(c, nominals, nx));
        for (size_t j = 0; j < nx; j++) {
            if (!(isfinite(nominals[j]) && nominals[j] > 0.0)) {
                FAIL("nominal of state %zu = %g", j, nominals[j]);
            }
        }
    }
    derivatives_at(c, k, 0.0, x, dx);
    CHECK(fmi.get_event_indicators(c, z, ni));
    me_outputs(c, k, 0.0, x, dx);

    /* the FMU state of step 50, restored at step 60: steps 50 to 60 again */
    fmi2FMUstate copy = NULL;
    double x50[MAX_X], x60[MAX_X], z50[MAX_Z];
    long events = 0, events50 = 0;
    int again = 0;
    for (long i = 0; i < n; i++) {
        double t = (double)i * h;
        if (i == 50 && !again) {
            copy = saved_and_copied(c, k);
            memcpy(x50, x, sizeof x50);
            memcpy(z50, z, sizeof z50);
            events50 = events;
        }
        if (i == 60 && !again) {
            memcpy(x60, x, sizeof x60);
            CHECK(fmi.set_fmu_state(c, copy));
            CHECK(fmi.free_fmu_state(c, &copy));
            double restored[MAX_X];
            CHECK(fmi.get_continuous_states(c, restored, nx));
            if (memcmp(restored, x50, nx * sizeof x50[0]) != 0) {
                FAIL("fmi2SetFMUstate restored state 0 = %.17g, saved %.17g", restored[0],
                     x50[0]);
            }
            memcpy(x, x50, sizeof x);
            memcpy(z, z50, sizeof z);
            events = events50;
            restores++;
            again = 1;
            i = 50;
            t = (double)i * h;
            derivatives_at(c, k, t, x, dx);
        }
        if (i == 60 && again == 1) {
            if (memcmp(x, x60, nx * sizeof x[0]) != 0) {
                FAIL("after fmi2SetFMUstate, steps 50 to 60 again end at state 0 = %.17g, "
                     "before at %.17g",
                     x[0], x60[0]);
            }
            again = 2;
        }

        /* dx holds the derivatives at (t, x) */
        double next[MAX_X];
        if (rk4) {
            double k2[MAX_X], k3[MAX_X], k4[MAX_X], p[MAX_X];
            for (size_t j = 0; j < nx; j++) p[j] = x[j] + 0.5 * h * dx[j];
            derivatives_at(c, k, t + 0.5 * h, p, k2);
            for (size_t j = 0; j < nx; j++) p[j] = x[j] + 0.5 * h * k2[j];
            derivatives_at(c, k, t + 0.5 * h, p, k3);
            for (size_t j = 0; j < nx; j++) p[j] = x[j] + h * k3[j];
            derivatives_at(c, k, t + h, p, k4);
            for (size_t j = 0; j < nx; j++)
                next[j] = x[j] + h / 6.0 * (dx[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
        } else {
            for (size_t j = 0; j < nx; j++) next[j] = x[j] + h * dx[j];
        }
        memcpy(x, next, sizeof x);
        derivatives_at(c, k, t + h, x, dx);
        CHECK(fmi.get_event_indicators(c, z_new, ni));
        fmi2Boolean enter_event_mode = fmi2False, terminate_simulation = fmi2False;
        CHECK(fmi.completed_integrator_step(c, fmi2True, &enter_event_mode,
                                            &terminate_simulation));
        if (terminate_simulation) {
            FAIL("fmi2CompletedIntegratorStep asks to terminate at t = %g", t + h);
        }
        me_outputs(c, k, t + h, x, dx);
        int crossed = 0;
        for (size_t j = 0; j < ni; j++) {
            if (!isfinite(z_new[j])) {
                FAIL("event indicator %zu = %g at t = %g", j, z_new[j], t + h);
            }
            crossed |= (z[j] > 0.0) != (z_new[j] > 0.0);
        }
        if (crossed || enter_event_mode) {
            events++;
            CHECK(fmi.enter_event_mode(c));
            event_iteration(c, k, x);
            derivatives_at(c, k, t + h, x, dx);
            CHECK(fmi.get_event_indicators(c, z_new, ni));
        }
        memcpy(z, z_new, sizeof z);
        if (again != 1) {
            probe(i, n, heap, rss);
        }
    }
    if (copy != NULL) {
        CHECK(fmi.free_fmu_state(c, &copy)); /* (fewer than 60 steps) */
    }
    /* the force drive's tendon.forceIn goes below zero within the first second */
    if (!is_inverse(k) && n >= 1000 && events == 0) {
        FAIL("no event in %ld steps", n);
    }
    events_total += events;
    events_inverse += is_inverse(k) ? events : 0;
    double last[MAX_X];
    CHECK(fmi.get_continuous_states(c, last, nx));
    if (memcmp(last, x, nx * sizeof x[0]) != 0) {
        FAIL("fmi2GetContinuousStates gives %.17g at the end, the solver has %.17g", last[0],
             x[0]);
    }
    finished(c, k, &env, logging);
}

static void lifecycle(int k, long n, long *heap, long *rss) {
    if (is_model_exchange(k)) {
        me_lifecycle(k, n, heap, rss);
    } else {
        cs_lifecycle(k, n, heap, rss);
    }
}

static void *need(void *library, const char *name) {
    void *f = dlsym(library, name);
    if (f == NULL) {
        fprintf(stderr, "host: %s missing: %s\n", name, dlerror());
        exit(4);
    }
    return f;
}

#define NEED(field, name) fmi.field = (name##TYPE *)need(library, #name)

/* The first instance k >= from of the interface `me`. */
static int next_of(int from, int me) {
    while (is_model_exchange(from) != me) {
        from++;
    }
    return from;
}

int main(int argc, char **argv) {
    if (argc < 6 || (strcmp(argv[5], "measure") != 0 && strcmp(argv[5], "valgrind") != 0 &&
                     strcmp(argv[5], "leak") != 0)) {
        fprintf(stderr, "usage: host LIBRARY GUID INSTANCES STEPS measure|valgrind|leak "
                        "[name=vr ...] [:nx=N :ni=N :state=vr ... :derivative=vr ...]\n");
        return 4;
    }
    guid = argv[2];
    int instances = atoi(argv[3]);
    long steps = atol(argv[4]);
    int measure = strcmp(argv[5], "measure") == 0;
    int k = -1; /* (for FAIL and CHECK: no instance yet) */
    for (int i = 6; i < argc; i++) {
        char *eq = strchr(argv[i], '=');
        if (eq == NULL) {
            fprintf(stderr, "host: expected name=vr, got %s\n", argv[i]);
            return 4;
        }
        *eq = '\0';
        unsigned long value = strtoul(eq + 1, NULL, 10);
        if (strcmp(argv[i], ":nx") == 0) {
            nx = value;
        } else if (strcmp(argv[i], ":ni") == 0) {
            ni = value;
        } else if (strcmp(argv[i], ":state") == 0 && n_state_vrs < MAX_X) {
            state_vrs[n_state_vrs++] = (fmi2ValueReference)value;
        } else if (strcmp(argv[i], ":derivative") == 0 && n_derivative_vrs < MAX_X) {
            derivative_vrs[n_derivative_vrs++] = (fmi2ValueReference)value;
        } else if (n_vrs < MAX_VRS) {
            vrs[n_vrs].name = argv[i];
            vrs[n_vrs].vr = (fmi2ValueReference)value;
            n_vrs++;
        } else {
            fprintf(stderr, "host: more than %d value references\n", MAX_VRS);
            return 4;
        }
    }
    if (nx < 1 || nx > MAX_X || ni < 1 || ni > MAX_Z || n_state_vrs != nx ||
        n_derivative_vrs != nx) {
        fprintf(stderr,
                "host: Model Exchange needs :nx=1..%d, :ni=1..%d and nx :state and :derivative "
                "value references (got nx %zu, ni %zu, %zu and %zu)\n",
                MAX_X, MAX_Z, nx, ni, n_state_vrs, n_derivative_vrs);
        return 4;
    }
    for (size_t j = 0; j < N_OUTPUTS; j++) {
        output_vrs[j] = vr_of(OUTPUTS[j]);
    }

    void *library = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (library == NULL) {
        fprintf(stderr, "host: dlopen: %s\n", dlerror());
        return 4;
    }
    NEED(instantiate, fmi2Instantiate);
    NEED(free_instance, fmi2FreeInstance);
    NEED(set_debug_logging, fmi2SetDebugLogging);
    NEED(setup_experiment, fmi2SetupExperiment);
    NEED(enter_initialization_mode, fmi2EnterInitializationMode);
    NEED(exit_initialization_mode, fmi2ExitInitializationMode);
    NEED(terminate, fmi2Terminate);
    NEED(get_real, fmi2GetReal);
    NEED(set_real, fmi2SetReal);
    NEED(set_integer, fmi2SetInteger);
    NEED(get_fmu_state, fmi2GetFMUstate);
    NEED(set_fmu_state, fmi2SetFMUstate);
    NEED(free_fmu_state, fmi2FreeFMUstate);
    NEED(serialized_fmu_state_size, fmi2SerializedFMUstateSize);
    NEED(serialize_fmu_state, fmi2SerializeFMUstate);
    NEED(deserialize_fmu_state, fmi2DeSerializeFMUstate);
    NEED(set_real_input_derivatives, fmi2SetRealInputDerivatives);
    NEED(do_step, fmi2DoStep);
    NEED(get_real_status, fmi2GetRealStatus);
    NEED(enter_event_mode, fmi2EnterEventMode);
    NEED(new_discrete_states, fmi2NewDiscreteStates);
    NEED(enter_continuous_time_mode, fmi2EnterContinuousTimeMode);
    NEED(completed_integrator_step, fmi2CompletedIntegratorStep);
    NEED(set_time, fmi2SetTime);
    NEED(set_continuous_states, fmi2SetContinuousStates);
    NEED(get_derivatives, fmi2GetDerivatives);
    NEED(get_event_indicators, fmi2GetEventIndicators);
    NEED(get_continuous_states, fmi2GetContinuousStates);
    NEED(get_nominals_of_continuous_states, fmi2GetNominalsOfContinuousStates);

    /* the reference: after the first instance of each interface (k = 0 and 2) */
    long after_first = 0;
    int first_me = next_of(0, 1);
    int model_exchange = 0;
    for (k = 0; k < instances; k++) {
        lifecycle(k, steps, NULL, NULL);
        model_exchange += is_model_exchange(k);
        if (k == first_me || (k == 0 && instances <= first_me)) {
            after_first = (long)mallinfo2().uordblks;
        }
    }
    long after_all = (long)mallinfo2().uordblks;
    if (strcmp(argv[5], "leak") == 0) {
        static void *volatile lost;
        lost = malloc(64);
        memset(lost, 1, 64);
        lost = NULL;
    }
    printf("host: %d instances x %ld steps (%d Model Exchange: %ld events, %ld in the "
           "inverse-dynamics drive; %ld FMU states restored)\n",
           instances, steps, model_exchange, events_total, events_inverse, restores);
    if (!measure) {
        return dlclose(library) == 0 ? 0 : 4;
    }
    printf("host: heap in use after the first instance of each interface / the last "
           "instance: %ld / %ld bytes\n",
           after_first, after_all);
    if (after_all != after_first) {
        fprintf(stderr, "host: heap in use grew by %ld bytes over %d instances\n",
                after_all - after_first, instances - first_me - 1);
        return 3;
    }

    /* the probes themselves first touch stdio's code and buffers: warm them up */
    (void)resident_bytes();
    (void)mallinfo2();

    /* memory must not grow with the number of steps: one more instance of each interface */
    for (int me = 0; me <= 1; me++) {
        long heap[2] = {0, 0}, rss[2] = {0, 0};
        k = next_of(instances, me);
        lifecycle(k, steps, heap, rss);
        printf("host: one more %s instance: heap in use after 100 / %ld steps: %ld / %ld bytes, "
               "resident %ld / %ld bytes\n",
               me ? "Model Exchange" : "Co-Simulation", steps, heap[0], heap[1], rss[0], rss[1]);
        fflush(stdout);
        if (steps >= 100 && (heap[1] != heap[0] || rss[1] != rss[0])) {
            fprintf(stderr, "host: memory grew between step 100 and step %ld (%s)\n", steps,
                    me ? "Model Exchange" : "Co-Simulation");
            return 3;
        }
    }
    if (dlclose(library) != 0) {
        fprintf(stderr, "host: dlclose: %s\n", dlerror());
        return 4;
    }
    return 0;
}
