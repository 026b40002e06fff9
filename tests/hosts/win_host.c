/*
 * A plain C FMI 2.0 host for Windows, for the wine tests of the FMUs
 * (tests/windows.rs and each FMU crate's tests/windows.rs, through
 * tests/support/src/wine.rs): loads binaries/win64/<MODEL_IDENTIFIER>.dll of
 * an unzipped FMU with LoadLibraryA, as a Windows simulation tool does, and
 * runs one Co-Simulation and one Model Exchange instance through it. It is
 * compiled with MinGW-w64's x86_64-w64-mingw32-gcc against the FMI 2.0.1
 * headers of tests/fixtures/fmi2 and run under wine64 on Linux; it prints what
 * the FMU computes, and the Rust tests compare that with closed forms.
 *
 *   win_host.exe FMU_DIR MODEL_IDENTIFIER GUID [ARG ...]
 *
 * FMU_DIR is the unzipped FMU as a Windows path (Z:\...), MODEL_IDENTIFIER
 * the DLL's name (modelDescription.xml's modelIdentifier). ARGs:
 *   vr:NAME=VR      the value reference of a variable (from modelDescription.xml)
 *   int:NAME=V      an Integer/Enumeration parameter set in both instances
 *   real:NAME=V     a Real parameter set in both instances
 *   cs:NAME=V       a Real of the Co-Simulation instance set in Initialization
 *                   Mode after the parameters: an input, held until a cs@ sets
 *                   it again, or a parameter of that instance alone
 *   cs@K:NAME=V     a Real input of the Co-Simulation instance set to V at the
 *                   communication point K*cs.h (after its record is printed,
 *                   before the step from it), then held
 *   me:NAME=V       a Real input of the Model Exchange instance, ...
 *   ramp:NAME=R     ... rising at R per second from its me: value
 *   out:NAME        a Real output printed after every Co-Simulation step and
 *                   at every Model Exchange point
 *   nx=N ni=N       the numbers of continuous states (0 to 8) and event
 *                   indicators (0 to 8)
 *   state=VR derivative=VR   the value references of the states and of
 *                   their derivatives, in order (Model Exchange)
 *   cs.h=H cs.steps=N me.h=H me.steps=N   the step sizes and numbers
 *
 * It prints, one record a line, each value with 17 significant digits:
 *   version V / platform P           fmi2GetVersion, fmi2GetTypesPlatform
 *   location URI                     the fmuResourceLocation it passes
 *   log STATUS CATEGORY MESSAGE      every message of the FMU's logger
 *   cs t=T status=S NAME=V ...       after fmi2ExitInitializationMode (status
 *                                    -1) and every fmi2DoStep: the outputs
 *   me t=T x0=X dx0=D z0=Z NAME=V ...  every evaluation point of the explicit
 *                                    Euler solver: the states set, the
 *                                    derivatives and event indicators the FMU
 *                                    returns, the inputs set, the outputs
 *   me-event t=T                     an event handled
 *   done                             everything passed
 * Exit status: 0 all good, 2 an FMI call failed, 4 usage or loading problem.
 */
#define __USE_MINGW_ANSI_STDIO 1 /* C99 printf: %zu, 17 significant digits */
#include <windows.h>

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* the FMI 2.0.1 standard headers (tests/fixtures/fmi2) */
#include "fmi2FunctionTypes.h"

static HMODULE dll;

static FARPROC need(const char *name) {
    FARPROC f = GetProcAddress(dll, name);
    if (f == NULL) {
        printf("win_host: %s is not exported (GetProcAddress error %lu)\n", name,
               (unsigned long)GetLastError());
        exit(4);
    }
    return f;
}

/* (through void (*)(void), the generic function pointer type gcc accepts casts from) */
#define NEED(name) name##TYPE *name = (name##TYPE *)(void (*)(void))need(#name)

/* ---- the command line */

#define MAX_ARGS 256
#define MAX_X 8
#define MAX_Z 8
struct named {
    const char *name;
    double value;
};
static struct named vrs[MAX_ARGS], ints[MAX_ARGS], reals[MAX_ARGS], cs_inputs[MAX_ARGS],
    me_inputs[MAX_ARGS], ramps[MAX_ARGS];
static int n_vrs, n_ints, n_reals, n_cs_inputs, n_me_inputs, n_ramps;
/* cs@K:NAME=V */
struct timed {
    long step;
    const char *name;
    double value;
};
static struct timed cs_changes[MAX_ARGS];
static int n_cs_changes;
static const char *outputs[MAX_ARGS];
static int n_outputs;
static size_t nx, ni, n_states, n_derivatives;
static fmi2ValueReference state_vrs[MAX_X], derivative_vrs[MAX_X];
static double cs_h = 0.01, me_h = 0.001;
static long cs_steps = 100, me_steps = 10;

static void usage(const char *why) {
    printf("win_host: %s\nusage: win_host.exe FMU_DIR MODEL_IDENTIFIER GUID [vr:NAME=VR "
           "int:NAME=V real:NAME=V cs:NAME=V cs@K:NAME=V me:NAME=V ramp:NAME=R out:NAME nx=N "
           "ni=N state=VR derivative=VR cs.h=H cs.steps=N me.h=H me.steps=N ...]\n",
           why);
    exit(4);
}

static void add(struct named *list, int *n, const char *name, double value) {
    if (*n >= MAX_ARGS) {
        usage("too many arguments of one kind");
    }
    list[*n].name = name;
    list[*n].value = value;
    (*n)++;
}

static void parse(char *arg) {
    char *eq = strchr(arg, '=');
    if (strncmp(arg, "out:", 4) == 0 && eq == NULL) {
        if (n_outputs >= MAX_ARGS) {
            usage("too many out: arguments");
        }
        outputs[n_outputs++] = arg + 4;
        return;
    }
    if (eq == NULL) {
        usage(arg);
    }
    *eq = '\0';
    const char *value = eq + 1;
    char *end = NULL;
    double number = strtod(value, &end);
    if (end == value || *end != '\0') {
        usage(value);
    }
    if (strncmp(arg, "cs@", 3) == 0) {
        char *colon = NULL;
        long step = strtol(arg + 3, &colon, 10);
        if (colon == arg + 3 || *colon != ':' || colon[1] == '\0' || step < 0) {
            usage(arg);
        }
        if (n_cs_changes >= MAX_ARGS) {
            usage("too many cs@ arguments");
        }
        cs_changes[n_cs_changes].step = step;
        cs_changes[n_cs_changes].name = colon + 1;
        cs_changes[n_cs_changes].value = number;
        n_cs_changes++;
        return;
    }
    static const struct {
        const char *prefix;
        struct named *list;
        int *n;
    } lists[] = {
        {"vr:", vrs, &n_vrs},           {"int:", ints, &n_ints},
        {"real:", reals, &n_reals},     {"cs:", cs_inputs, &n_cs_inputs},
        {"me:", me_inputs, &n_me_inputs}, {"ramp:", ramps, &n_ramps},
    };
    for (size_t i = 0; i < sizeof lists / sizeof lists[0]; i++) {
        size_t len = strlen(lists[i].prefix);
        if (strncmp(arg, lists[i].prefix, len) == 0) {
            add(lists[i].list, lists[i].n, arg + len, number);
            return;
        }
    }
    if (strcmp(arg, "nx") == 0) {
        nx = (size_t)number;
    } else if (strcmp(arg, "ni") == 0) {
        ni = (size_t)number;
    } else if (strcmp(arg, "state") == 0 && n_states < MAX_X) {
        state_vrs[n_states++] = (fmi2ValueReference)number;
    } else if (strcmp(arg, "derivative") == 0 && n_derivatives < MAX_X) {
        derivative_vrs[n_derivatives++] = (fmi2ValueReference)number;
    } else if (strcmp(arg, "cs.h") == 0) {
        cs_h = number;
    } else if (strcmp(arg, "cs.steps") == 0) {
        cs_steps = (long)number;
    } else if (strcmp(arg, "me.h") == 0) {
        me_h = number;
    } else if (strcmp(arg, "me.steps") == 0) {
        me_steps = (long)number;
    } else {
        usage(arg);
    }
}

static fmi2ValueReference vr_of(const char *name) {
    for (int i = 0; i < n_vrs; i++) {
        if (strcmp(vrs[i].name, name) == 0) {
            return (fmi2ValueReference)vrs[i].value;
        }
    }
    printf("win_host: no vr:%s given\n", name);
    exit(4);
}

/* ---- the logger: every message on one line */

static void logger(fmi2ComponentEnvironment env, fmi2String instance, fmi2Status status,
                   fmi2String category, fmi2String format, ...) {
    (void)env;
    (void)instance;
    char text[2048];
    va_list args;
    va_start(args, format);
    int n = vsnprintf(text, sizeof text, format ? format : "(NULL format)", args);
    va_end(args);
    if (n < 0) {
        snprintf(text, sizeof text, "(unformattable message)");
    }
    for (char *p = text; *p; p++) {
        if (*p == '\n' || *p == '\r') {
            *p = ' ';
        }
    }
    printf("log %d %s %s\n", (int)status, category ? category : "?", text);
}

#define CHECK(call)                                                                          \
    do {                                                                                     \
        fmi2Status s_ = (call);                                                              \
        if (s_ > fmi2Warning) {                                                              \
            printf("win_host: %s returned %d (line %d)\n", #call, (int)s_, __LINE__);        \
            exit(2);                                                                         \
        }                                                                                    \
    } while (0)

/* Appends `text` to the URI, percent-encoded, backslashes as slashes. */
static size_t append_encoded(char *uri, size_t at, size_t size, const char *text) {
    for (const unsigned char *p = (const unsigned char *)text; *p && at + 4 < size; p++) {
        if (*p == '\\') {
            uri[at++] = '/';
        } else if ((*p >= 'A' && *p <= 'Z') || (*p >= 'a' && *p <= 'z') ||
                   (*p >= '0' && *p <= '9') || strchr("-._~/:", *p) != NULL) {
            uri[at++] = (char)*p;
        } else {
            at += (size_t)snprintf(uri + at, size - at, "%%%02X", *p);
        }
    }
    uri[at] = '\0';
    return at;
}

/* Prints ` NAME=V` for every out: output of `c` (a macro: the FMI functions are main's). */
#define PRINT_OUTPUTS(c)                                                                     \
    do {                                                                                     \
        for (int j = 0; j < n_outputs; j++) {                                                \
            fmi2ValueReference r = vr_of(outputs[j]);                                        \
            double y = 0.0;                                                                  \
            CHECK(fmi2GetReal(c, &r, 1, &y));                                                \
            printf(" %s=%.17g", outputs[j], y);                                              \
        }                                                                                    \
    } while (0)

/* `file:///Z:/dir/resources` for the Windows folder `dir` (FMI 2.0 section 2.1.7). */
static void resource_uri(const char *dir, char *uri, size_t size) {
    char full[MAX_PATH];
    DWORD n = GetFullPathNameA(dir, sizeof full, full, NULL);
    if (n == 0 || n >= sizeof full) {
        printf("win_host: GetFullPathName(%s) failed: %lu\n", dir, (unsigned long)GetLastError());
        exit(4);
    }
    size_t at = (size_t)snprintf(uri, size, "file:///");
    at = append_encoded(uri, at, size, full);
    append_encoded(uri, at, size, "\\resources");
}

int main(int argc, char **argv) {
    /* unbuffered: what was printed before a crash in the DLL is kept */
    setvbuf(stdout, NULL, _IONBF, 0);
    if (argc < 4) {
        usage("FMU_DIR, MODEL_IDENTIFIER and GUID are needed");
    }
    const char *fmu_dir = argv[1];
    const char *model_identifier = argv[2];
    const char *guid = argv[3];
    for (int i = 4; i < argc; i++) {
        parse(argv[i]);
    }
    if (nx > MAX_X || ni > MAX_Z || n_states != nx || n_derivatives != nx) {
        usage("Model Exchange needs nx=0..8, ni=0..8 and nx state= and derivative= value "
              "references");
    }

    char path[MAX_PATH];
    int n = snprintf(path, sizeof path, "%s\\binaries\\win64\\%s.dll", fmu_dir,
                     model_identifier);
    if (n < 0 || (size_t)n >= sizeof path) {
        usage("FMU_DIR and MODEL_IDENTIFIER make too long a path");
    }
    dll = LoadLibraryA(path);
    if (dll == NULL) {
        printf("win_host: LoadLibrary(%s) failed with error %lu\n", path,
               (unsigned long)GetLastError());
        return 4;
    }
    NEED(fmi2GetVersion);
    NEED(fmi2GetTypesPlatform);
    NEED(fmi2Instantiate);
    NEED(fmi2FreeInstance);
    NEED(fmi2SetDebugLogging);
    NEED(fmi2SetupExperiment);
    NEED(fmi2EnterInitializationMode);
    NEED(fmi2ExitInitializationMode);
    NEED(fmi2Terminate);
    NEED(fmi2GetReal);
    NEED(fmi2SetReal);
    NEED(fmi2SetInteger);
    NEED(fmi2DoStep);
    NEED(fmi2GetRealStatus);
    NEED(fmi2NewDiscreteStates);
    NEED(fmi2EnterEventMode);
    NEED(fmi2EnterContinuousTimeMode);
    NEED(fmi2CompletedIntegratorStep);
    NEED(fmi2SetTime);
    NEED(fmi2SetContinuousStates);
    NEED(fmi2GetContinuousStates);
    NEED(fmi2GetDerivatives);
    NEED(fmi2GetEventIndicators);
    printf("version %s\n", fmi2GetVersion());
    printf("platform %s\n", fmi2GetTypesPlatform());

    char uri[4 * MAX_PATH];
    resource_uri(fmu_dir, uri, sizeof uri);
    printf("location %s\n", uri);
    fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};

    /* the parameters of both instances, in Initialization Mode */
#define SET_PARAMETERS(c)                                                                    \
    do {                                                                                     \
        for (int i = 0; i < n_ints; i++) {                                                   \
            fmi2ValueReference r = vr_of(ints[i].name);                                      \
            fmi2Integer v = (fmi2Integer)ints[i].value;                                      \
            CHECK(fmi2SetInteger(c, &r, 1, &v));                                             \
        }                                                                                    \
        for (int i = 0; i < n_reals; i++) {                                                  \
            fmi2ValueReference r = vr_of(reals[i].name);                                     \
            CHECK(fmi2SetReal(c, &r, 1, &reals[i].value));                                   \
        }                                                                                    \
    } while (0)

    /* ---- Co-Simulation: constant inputs, cs.steps steps of cs.h */
    {
        /* logging on for fmi2Instantiate (which logs the resource folder it
           found), then off: the steps would log every call */
        fmi2Component c = fmi2Instantiate("win-cs", fmi2CoSimulation, guid, uri, &callbacks,
                                          fmi2False, fmi2True);
        if (c == NULL) {
            printf("win_host: fmi2Instantiate(fmi2CoSimulation) failed\n");
            return 2;
        }
        CHECK(fmi2SetDebugLogging(c, fmi2False, 0, NULL));
        CHECK(fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0));
        CHECK(fmi2EnterInitializationMode(c));
        SET_PARAMETERS(c);
        for (int i = 0; i < n_cs_inputs; i++) {
            fmi2ValueReference r = vr_of(cs_inputs[i].name);
            CHECK(fmi2SetReal(c, &r, 1, &cs_inputs[i].value));
        }
        CHECK(fmi2ExitInitializationMode(c));
        fmi2Status status = (fmi2Status)-1;
        for (long i = 0; i <= cs_steps; i++) {
            double t = (double)i * cs_h;
            if (i > 0) {
                status = fmi2DoStep(c, t - cs_h, cs_h, fmi2True);
                CHECK(status); /* fmi2Warning (a high tendon strain) is a result */
            }
            printf("cs t=%.17g status=%d", t, (int)status);
            PRINT_OUTPUTS(c);
            printf("\n");
            for (int j = 0; j < n_cs_changes; j++) {
                if (cs_changes[j].step == i) {
                    fmi2ValueReference r = vr_of(cs_changes[j].name);
                    CHECK(fmi2SetReal(c, &r, 1, &cs_changes[j].value));
                }
            }
        }
        double last = -1.0;
        CHECK(fmi2GetRealStatus(c, fmi2LastSuccessfulTime, &last));
        printf("cs-end lastSuccessfulTime=%.17g\n", last);
        CHECK(fmi2Terminate(c));
        fmi2FreeInstance(c);
    }

    /* ---- Model Exchange: explicit Euler, me.steps steps of me.h */
    {
        fmi2Component c = fmi2Instantiate("win-me", fmi2ModelExchange, guid, uri, &callbacks,
                                          fmi2False, fmi2False);
        if (c == NULL) {
            printf("win_host: fmi2Instantiate(fmi2ModelExchange) failed\n");
            return 2;
        }
        double inputs[MAX_ARGS];
        fmi2ValueReference input_vrs[MAX_ARGS];
        for (int i = 0; i < n_me_inputs; i++) {
            input_vrs[i] = vr_of(me_inputs[i].name);
        }
        /* the inputs at time t: me: values, plus ramp: rates times t */
#define SET_INPUTS(t)                                                                        \
    do {                                                                                     \
        for (int i = 0; i < n_me_inputs; i++) {                                              \
            inputs[i] = me_inputs[i].value;                                                  \
            for (int j = 0; j < n_ramps; j++) {                                              \
                if (strcmp(ramps[j].name, me_inputs[i].name) == 0) {                         \
                    inputs[i] += ramps[j].value * (t);                                       \
                }                                                                            \
            }                                                                                \
        }                                                                                    \
        if (n_me_inputs > 0) {                                                               \
            CHECK(fmi2SetReal(c, input_vrs, (size_t)n_me_inputs, inputs));                   \
        }                                                                                    \
    } while (0)
        CHECK(fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0));
        CHECK(fmi2EnterInitializationMode(c));
        SET_PARAMETERS(c);
        SET_INPUTS(0.0);
        CHECK(fmi2ExitInitializationMode(c));

        double x[MAX_X], dx[MAX_X], z[MAX_Z + 1];
        fmi2EventInfo info;
        /* the event iteration of Event Mode, then Continuous-Time Mode */
#define EVENT_ITERATION()                                                                    \
    do {                                                                                     \
        int iterations = 0;                                                                  \
        do {                                                                                 \
            memset(&info, 0, sizeof info);                                                   \
            CHECK(fmi2NewDiscreteStates(c, &info));                                          \
            if (info.terminateSimulation || ++iterations > 100) {                            \
                printf("win_host: the event iteration does not end\n");                      \
                return 2;                                                                    \
            }                                                                                \
        } while (info.newDiscreteStatesNeeded);                                              \
        CHECK(fmi2EnterContinuousTimeMode(c));                                               \
    } while (0)
        EVENT_ITERATION();
        CHECK(fmi2GetContinuousStates(c, x, nx));
        for (long i = 0; i <= me_steps; i++) {
            /* the point (t, x): time, inputs, states; the step to it completed */
            double t = (double)i * me_h;
            CHECK(fmi2SetTime(c, t));
            SET_INPUTS(t);
            CHECK(fmi2SetContinuousStates(c, x, nx));
            if (i > 0) {
                fmi2Boolean enter_event_mode = fmi2False, terminate = fmi2False;
                CHECK(fmi2CompletedIntegratorStep(c, fmi2True, &enter_event_mode, &terminate));
                if (terminate) {
                    printf("win_host: fmi2CompletedIntegratorStep asks to terminate\n");
                    return 2;
                }
                if (enter_event_mode) {
                    printf("me-event t=%.17g\n", t);
                    CHECK(fmi2EnterEventMode(c));
                    EVENT_ITERATION();
                    if (info.valuesOfContinuousStatesChanged) {
                        CHECK(fmi2GetContinuousStates(c, x, nx));
                    }
                }
            }
            CHECK(fmi2GetDerivatives(c, dx, nx));
            if (ni > 0) {
                CHECK(fmi2GetEventIndicators(c, z, ni));
            }
            /* the state and derivative variables, which must be the solver's */
            double s[MAX_X], d[MAX_X];
            CHECK(fmi2GetReal(c, state_vrs, nx, s));
            CHECK(fmi2GetReal(c, derivative_vrs, nx, d));
            printf("me t=%.17g", t);
            for (size_t j = 0; j < nx; j++) {
                printf(" x%zu=%.17g dx%zu=%.17g state%zu=%.17g derivative%zu=%.17g", j, x[j], j,
                       dx[j], j, s[j], j, d[j]);
            }
            for (size_t j = 0; j < ni; j++) {
                printf(" z%zu=%.17g", j, z[j]);
            }
            for (int j = 0; j < n_me_inputs; j++) {
                printf(" %s=%.17g", me_inputs[j].name, inputs[j]);
            }
            PRINT_OUTPUTS(c);
            printf("\n");
            /* explicit Euler */
            for (size_t j = 0; j < nx && i < me_steps; j++) {
                x[j] += me_h * dx[j];
            }
        }
        double last[MAX_X];
        CHECK(fmi2GetContinuousStates(c, last, nx));
        if (memcmp(last, x, nx * sizeof x[0]) != 0) {
            printf("win_host: fmi2GetContinuousStates gives %.17g, the solver has %.17g\n",
                   last[0], x[0]);
            return 2;
        }
        CHECK(fmi2Terminate(c));
        fmi2FreeInstance(c);
    }
    if (!FreeLibrary(dll)) {
        printf("win_host: FreeLibrary failed: %lu\n", (unsigned long)GetLastError());
        return 4;
    }
    printf("done\n");
    return 0;
}
