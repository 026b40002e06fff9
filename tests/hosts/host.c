/*
 * A plain C FMI 2.0 Co-Simulation host for tests/memory.rs: dlopens the
 * Achilles library and runs many complete instance lifecycles, as a
 * long-running simulation tool would, so that valgrind can check every
 * allocation the FMU makes is freed and no memory error happens.
 *
 *   host LIBRARY GUID INSTANCES STEPS MODE [name=vr ...]
 *
 * Each instance: fmi2Instantiate (with a logger written here, formatting with
 * vsnprintf), parameters, fmi2SetupExperiment, initialization, STEPS steps of
 * h = 1 ms reading the outputs after each, an FMU state saved, serialized,
 * deserialized and restored once, fmi2Terminate, fmi2FreeInstance. Every
 * fourth instance runs the inverse-dynamics drive (drive = 3) with a stance
 * of ground reaction force and a moving centre of pressure; the others the
 * force drive with a changing tendon.forceIn (some with input derivatives).
 * Every tenth instance logs everything.
 *
 * MODE "measure" (a native run) then checks that memory does not grow: the
 * heap in use (mallinfo2) after the last instance equals that after the first
 * (one-time initializations aside, nothing stays behind per instance), and on
 * one more instance the heap in use and the resident set (/proc/self/statm)
 * after 100 steps equal those after STEPS steps. Run it with glibc's
 * per-thread cache off (GLIBC_TUNABLES=glibc.malloc.tcache_count=0), whose
 * cached free blocks mallinfo2 counts as in use. MODE "valgrind" skips these
 * checks: valgrind replaces malloc and its own memory is in the resident set;
 * there valgrind's leak check is the measure. MODE "leak" is "valgrind" plus
 * 64 bytes deliberately lost, to show that the leak check sees a leak.
 *
 * The value references come from the command line (the test reads them from
 * modelDescription.xml). Exit status: 0 all good, 2 an FMI call or output was
 * wrong, 3 memory grew, 4 usage or loading problem.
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

/* ---- the FMI 2.0 types (fmi2TypesPlatform.h, fmi2FunctionTypes.h) */
typedef void *fmi2Component;
typedef void *fmi2ComponentEnvironment;
typedef void *fmi2FMUstate;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Integer;
typedef int fmi2Boolean;
typedef char fmi2Char;
typedef const fmi2Char *fmi2String;
typedef char fmi2Byte;
typedef enum { fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal, fmi2Pending } fmi2Status;
typedef enum { fmi2ModelExchange, fmi2CoSimulation } fmi2Type;
typedef enum { fmi2DoStepStatus, fmi2PendingStatus, fmi2LastSuccessfulTime, fmi2Terminated } fmi2StatusKind;

typedef void (*fmi2CallbackLogger)(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String,
                                   fmi2String, ...);
typedef void *(*fmi2CallbackAllocateMemory)(size_t, size_t);
typedef void (*fmi2CallbackFreeMemory)(void *);
typedef void (*fmi2StepFinished)(fmi2ComponentEnvironment, fmi2Status);
typedef struct {
    fmi2CallbackLogger logger;
    fmi2CallbackAllocateMemory allocateMemory;
    fmi2CallbackFreeMemory freeMemory;
    fmi2StepFinished stepFinished;
    fmi2ComponentEnvironment componentEnvironment;
} fmi2CallbackFunctions;

typedef fmi2Component (*Instantiate)(fmi2String, fmi2Type, fmi2String, fmi2String,
                                     const fmi2CallbackFunctions *, fmi2Boolean, fmi2Boolean);
typedef void (*FreeInstance)(fmi2Component);
typedef fmi2Status (*SetDebugLogging)(fmi2Component, fmi2Boolean, size_t, const fmi2String[]);
typedef fmi2Status (*SetupExperiment)(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean,
                                      fmi2Real);
typedef fmi2Status (*Simple)(fmi2Component);
typedef fmi2Status (*GetReal)(fmi2Component, const fmi2ValueReference[], size_t, fmi2Real[]);
typedef fmi2Status (*SetReal)(fmi2Component, const fmi2ValueReference[], size_t, const fmi2Real[]);
typedef fmi2Status (*SetInteger)(fmi2Component, const fmi2ValueReference[], size_t,
                                 const fmi2Integer[]);
typedef fmi2Status (*SetRealInputDerivatives)(fmi2Component, const fmi2ValueReference[], size_t,
                                              const fmi2Integer[], const fmi2Real[]);
typedef fmi2Status (*DoStep)(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean);
typedef fmi2Status (*GetFMUstate)(fmi2Component, fmi2FMUstate *);
typedef fmi2Status (*SetFMUstate)(fmi2Component, fmi2FMUstate);
typedef fmi2Status (*FreeFMUstate)(fmi2Component, fmi2FMUstate *);
typedef fmi2Status (*SerializedFMUstateSize)(fmi2Component, fmi2FMUstate, size_t *);
typedef fmi2Status (*SerializeFMUstate)(fmi2Component, fmi2FMUstate, fmi2Byte[], size_t);
typedef fmi2Status (*DeSerializeFMUstate)(fmi2Component, const fmi2Byte[], size_t, fmi2FMUstate *);
typedef fmi2Status (*GetRealStatus)(fmi2Component, fmi2StatusKind, fmi2Real *);

static struct {
    Instantiate instantiate;
    FreeInstance free_instance;
    SetDebugLogging set_debug_logging;
    SetupExperiment setup_experiment;
    Simple enter_initialization_mode, exit_initialization_mode, terminate, reset;
    GetReal get_real;
    SetReal set_real;
    SetInteger set_integer;
    SetRealInputDerivatives set_real_input_derivatives;
    DoStep do_step;
    GetFMUstate get_fmu_state;
    SetFMUstate set_fmu_state;
    FreeFMUstate free_fmu_state;
    SerializedFMUstateSize serialized_fmu_state_size;
    SerializeFMUstate serialize_fmu_state;
    DeSerializeFMUstate deserialize_fmu_state;
    GetRealStatus get_real_status;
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

/* ---- value references from the command line */

struct vr {
    const char *name;
    fmi2ValueReference vr;
};
static struct vr vrs[64];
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

#define CHECK(call)                                                                              \
    do {                                                                                         \
        fmi2Status s_ = (call);                                                                  \
        if (s_ > fmi2Warning) {                                                                  \
            fprintf(stderr, "host: %s returned %d (instance %d, line %d)\n", #call, (int)s_, k, \
                    __LINE__);                                                                   \
            exit(2);                                                                             \
        }                                                                                        \
    } while (0)

static const char *guid;
static long steps;
static const double h = 1e-3;

/* The inputs at time t of instance k's trial. */
static void set_inputs(fmi2Component c, int k, int inverse, double t) {
    if (inverse) {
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
        fmi2ValueReference r = vr_of("tendon.forceIn");
        fmi2Real force = 500.0 + 400.0 * sin(2 * M_PI * (1.0 + 0.1 * (k % 7)) * t);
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

/* One full lifecycle of instance k with `n` steps; `probe` measures memory at steps 100 and n. */
static void lifecycle(int k, long n, long *heap, long *rss) {
    char name[32];
    snprintf(name, sizeof name, "host-%d", k);
    struct environment env = {name, 0, 0};
    fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, &env};
    int logging = k % 10 == 0 && heap == NULL;
    fmi2Component c = fmi.instantiate(name, fmi2CoSimulation, guid, NULL, &callbacks, 0, logging);
    if (c == NULL) {
        fprintf(stderr, "host: fmi2Instantiate failed for %s\n", name);
        exit(2);
    }
    if (logging) {
        CHECK(fmi.set_debug_logging(c, 1, 0, NULL));
    }
    int inverse = k % 4 == 3;
    CHECK(fmi.setup_experiment(c, 0, 0.0, 0.0, 1, (double)n * h + 1.0));
    CHECK(fmi.enter_initialization_mode(c));
    {
        const fmi2ValueReference r[] = {vr_of("drive"), vr_of("tendon.alpha"), vr_of("preset")};
        const fmi2Integer v[] = {inverse ? 3 : 1, 1 + k % 3, 1 + k % 21};
        CHECK(fmi.set_integer(c, r, 3, v));
        const fmi2ValueReference q[] = {vr_of("tendon.momentArm"), vr_of("muscle.restLength")};
        const fmi2Real w[] = {0.045 + 0.001 * (k % 10), 0.2 + 0.01 * (k % 7)};
        CHECK(fmi.set_real(c, q, 2, w));
    }
    set_inputs(c, k, inverse, 0.0);
    CHECK(fmi.exit_initialization_mode(c));

    double y[N_OUTPUTS];
    for (long i = 0; i < n; i++) {
        double t = (double)i * h;
        set_inputs(c, k, inverse, t);
        CHECK(fmi.do_step(c, t, h, 1));
        CHECK(fmi.get_real(c, output_vrs, N_OUTPUTS, y));
        for (size_t j = 0; j < N_OUTPUTS; j++) {
            if (!isfinite(y[j])) {
                fprintf(stderr, "host: %s = %g at t = %g (instance %d)\n", OUTPUTS[j], y[j], t + h, k);
                exit(2);
            }
        }
        if (i == 50) {
            /* an FMU state: saved, serialized, deserialized, restored, freed
               (before the first memory probe: its one-time allocations, such
               as the instance's list of states, are not growth) */
            fmi2FMUstate saved = NULL, copy = NULL;
            size_t size = 0;
            CHECK(fmi.get_fmu_state(c, &saved));
            CHECK(fmi.serialized_fmu_state_size(c, saved, &size));
            fmi2Byte *bytes = malloc(size);
            CHECK(fmi.serialize_fmu_state(c, saved, bytes, size));
            CHECK(fmi.deserialize_fmu_state(c, bytes, size, &copy));
            free(bytes);
            CHECK(fmi.set_fmu_state(c, copy));
            CHECK(fmi.free_fmu_state(c, &copy));
            if (k % 2 == 0) {
                CHECK(fmi.free_fmu_state(c, &saved)); /* odd instances leave it to fmi2FreeInstance */
            }
        }
        if (heap != NULL && (i + 1 == 100 || i + 1 == n)) {
            int at = i + 1 == 100 ? 0 : 1;
            rss[at] = resident_bytes();
            heap[at] = (long)mallinfo2().uordblks;
        }
    }
    double last = 0.0;
    CHECK(fmi.get_real_status(c, fmi2LastSuccessfulTime, &last));
    if (fabs(last - (double)n * h) > 1e-9 * (double)n) {
        fprintf(stderr, "host: lastSuccessfulTime = %g after %ld steps\n", last, n);
        exit(2);
    }
    CHECK(fmi.terminate(c));
    fmi.free_instance(c);
    if (env.errors != 0 || (logging && env.messages == 0)) {
        fprintf(stderr, "host: %s logged %lu errors, %lu messages\n", name, env.errors, env.messages);
        exit(2);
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

int main(int argc, char **argv) {
    if (argc < 6 || (strcmp(argv[5], "measure") != 0 && strcmp(argv[5], "valgrind") != 0 &&
                     strcmp(argv[5], "leak") != 0)) {
        fprintf(stderr,
                "usage: host LIBRARY GUID INSTANCES STEPS measure|valgrind|leak [name=vr ...]\n");
        return 4;
    }
    guid = argv[2];
    long instances = atol(argv[3]);
    steps = atol(argv[4]);
    int measure = strcmp(argv[5], "measure") == 0;
    for (int i = 6; i < argc && n_vrs < 64; i++) {
        char *eq = strchr(argv[i], '=');
        if (eq == NULL) {
            fprintf(stderr, "host: expected name=vr, got %s\n", argv[i]);
            return 4;
        }
        *eq = '\0';
        vrs[n_vrs].name = argv[i];
        vrs[n_vrs].vr = (fmi2ValueReference)strtoul(eq + 1, NULL, 10);
        n_vrs++;
    }
    for (size_t j = 0; j < N_OUTPUTS; j++) {
        output_vrs[j] = vr_of(OUTPUTS[j]);
    }

    void *library = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (library == NULL) {
        fprintf(stderr, "host: dlopen: %s\n", dlerror());
        return 4;
    }
    fmi.instantiate = (Instantiate)need(library, "fmi2Instantiate");
    fmi.free_instance = (FreeInstance)need(library, "fmi2FreeInstance");
    fmi.set_debug_logging = (SetDebugLogging)need(library, "fmi2SetDebugLogging");
    fmi.setup_experiment = (SetupExperiment)need(library, "fmi2SetupExperiment");
    fmi.enter_initialization_mode = (Simple)need(library, "fmi2EnterInitializationMode");
    fmi.exit_initialization_mode = (Simple)need(library, "fmi2ExitInitializationMode");
    fmi.terminate = (Simple)need(library, "fmi2Terminate");
    fmi.reset = (Simple)need(library, "fmi2Reset");
    fmi.get_real = (GetReal)need(library, "fmi2GetReal");
    fmi.set_real = (SetReal)need(library, "fmi2SetReal");
    fmi.set_integer = (SetInteger)need(library, "fmi2SetInteger");
    fmi.set_real_input_derivatives =
        (SetRealInputDerivatives)need(library, "fmi2SetRealInputDerivatives");
    fmi.do_step = (DoStep)need(library, "fmi2DoStep");
    fmi.get_fmu_state = (GetFMUstate)need(library, "fmi2GetFMUstate");
    fmi.set_fmu_state = (SetFMUstate)need(library, "fmi2SetFMUstate");
    fmi.free_fmu_state = (FreeFMUstate)need(library, "fmi2FreeFMUstate");
    fmi.serialized_fmu_state_size =
        (SerializedFMUstateSize)need(library, "fmi2SerializedFMUstateSize");
    fmi.serialize_fmu_state = (SerializeFMUstate)need(library, "fmi2SerializeFMUstate");
    fmi.deserialize_fmu_state = (DeSerializeFMUstate)need(library, "fmi2DeSerializeFMUstate");
    fmi.get_real_status = (GetRealStatus)need(library, "fmi2GetRealStatus");

    long after_first = 0;
    for (int k = 0; k < instances; k++) {
        lifecycle(k, steps, NULL, NULL);
        if (k == 0) {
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
    if (!measure) {
        printf("host: %ld instances x %ld steps\n", instances, steps);
        return dlclose(library) == 0 ? 0 : 4;
    }
    printf("host: %ld instances x %ld steps; heap in use after the first / last instance: "
           "%ld / %ld bytes\n",
           instances, steps, after_first, after_all);
    if (after_all != after_first) {
        fprintf(stderr, "host: heap in use grew by %ld bytes over %ld instances\n",
                after_all - after_first, instances - 1);
        return 3;
    }

    /* the probes themselves first touch stdio's code and buffers: warm them up */
    (void)resident_bytes();
    (void)mallinfo2();

    /* memory must not grow with the number of steps */
    long heap[2] = {0, 0}, rss[2] = {0, 0};
    lifecycle((int)instances, steps, heap, rss);
    printf("host: one more instance: heap in use after 100 / %ld steps: %ld / %ld bytes, "
           "resident %ld / %ld bytes\n",
           steps, heap[0], heap[1], rss[0], rss[1]);
    fflush(stdout);
    if (steps >= 100 && (heap[1] != heap[0] || rss[1] != rss[0])) {
        fprintf(stderr, "host: memory grew between step 100 and step %ld\n", steps);
        return 3;
    }
    if (dlclose(library) != 0) {
        fprintf(stderr, "host: dlclose: %s\n", dlerror());
        return 4;
    }
    return 0;
}
