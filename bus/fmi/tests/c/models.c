/* models.c: lockstep-fmi's own test FMUs, five small co-simulation models, each buildable
 * as an FMI 2.0 or an FMI 3.0 co-simulation FMU:
 *
 *   cc -shared -fPIC -O2 -fvisibility=hidden -DFMI_VERSION=2 -DMODEL_VANDERPOL \
 *      bus/fmi/tests/c/models.c -lm -o VanDerPol.so
 *
 * (FMI_VERSION = 2 or 3; MODEL_VANDERPOL, MODEL_DAHLQUIST, MODEL_BOUNCINGBALL, MODEL_STAIR or
 * MODEL_FEEDTHROUGH). build.sh beside this file builds and zips all ten FMUs; each model's
 * modelDescription.xml is <Model>/FMI2.xml or <Model>/FMI3.xml beside this file, and its
 * value references are the `case` labels below. The models, their variables' names and
 * their equations are the usual ones of these textbook examples (the names follow the
 * Modelica Reference FMUs so that users recognise them); the code is written from the
 * equations and the FMI standards (fmi_types.h cites the sections).
 *
 * Integration: forward Euler with a FIXED INTERNAL STEP of DT = 1e-3 s. fmi2DoStep /
 * fmi3DoStep(t, h) takes round(h / DT) internal steps and requires h to be a positive integer
 * multiple of DT (to 1e-9 relative; otherwise it returns Error), and t to be the FMU's
 * current time (to 1e-9 relative). Events are checked after every internal step.
 *
 *   VanDerPol     der(x0) = x1, der(x1) = mu (1 - x0^2) x1 - x0 + u; x0(0) = 2, x1(0) = 0,
 *                 mu = 1, u an input (start 0: the textbook oscillator)
 *   Dahlquist     der(x) = -k x; x(0) = 1, k = 1
 *   BouncingBall  der(h) = v, der(v) = g; h(0) = 1, v(0) = 0, g = -9.81, e = 0.7 in [0.5, 1];
 *                 event when h <= 0 and v < 0: h = 0, v = -e v, and if then v < v_min (= 0.1,
 *                 a constant) v = 0 (the ball lies still)
 *   Stair         counter (Integer / Int32 output, start 1, max 10) is incremented by a time
 *                 event every 1 s after the start time (t = 1, 2, ...); when it reaches 10
 *                 (t = 9 from t0 = 0) the FMU ends the simulation: that doStep and every later
 *                 one return fmi2Discard (FMI 2.0; fmi2GetBooleanStatus(fmi2Terminated) is then
 *                 true) or set terminateSimulation = true with fmi3OK (FMI 3.0).
 *   Feedthrough   outputs = inputs, immediately (direct feedthrough: every get of an output
 *                 reads its input): Float64_continuous_input -> Float64_continuous_output,
 *                 Integer_input -> Integer_output (FMI 3.0: Int32_input -> Int32_output),
 *                 Boolean_input -> Boolean_output; FMI 3.0 also Int64_input -> Int64_output and
 *                 UInt64_input -> UInt64_output, and two inputs of other types,
 *                 Float32_continuous_input and String_input (values kept, no output); two
 *                 parameters Float64_fixed_parameter and Float64_tunable_parameter.
 *
 * Shared plumbing: instantiate (checks the GUID / instantiationToken), setup experiment /
 * enter / exit initialization mode, get/set of each type by value reference (unknown
 * references, wrong phases and non-settable variables are Errors with a log message), doStep,
 * terminate, reset, free, and get/set/free/serialize/deserialize of the FMU state: the state
 * is a copy of the model's `Model` struct (no pointers in it), serialized as a 16-byte
 * header ("LSFM", FMI version, sizeof(Model), model tag) followed by a memcpy of the struct;
 * deserializing checks the header and the size. Everything else of the API (FMI 2.0: the
 * co-simulation input/output derivatives, directional derivatives, cancelStep; FMI 3.0: Event
 * Mode, clocks, derivatives, dependencies, and the Model Exchange and Scheduled Execution
 * functions, which an FMI 3.0 binary exports too) logs and returns Error (NULL for the
 * instantiate functions of the other interface types).
 *
 * Logging: Discard, Error and Fatal are always logged (they explain the status a master
 * receives), and so is Stair's end of the simulation (FMI 3.0: category logTerminate, status
 * OK); event messages (category logEvents) only when logging is on. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi_types.h"

#if !defined(FMI_VERSION) || (FMI_VERSION != 2 && FMI_VERSION != 3)
#error "define FMI_VERSION as 2 or 3"
#endif

/* The fixed internal step (s). */
#define DT 1e-3

/* Statuses: the same numbers in FMI 2.0 and 3.0. */
enum { S_OK = 0, S_WARNING = 1, S_DISCARD = 2, S_ERROR = 3, S_FATAL = 4 };

typedef enum { K_F64, K_I32, K_I64, K_U64, K_BOOL, K_F32, K_STR } Kind;

typedef union {
    double f64;
    float f32;
    int32_t i32;
    int64_t i64;
    uint64_t u64;
    bool b;
    const char *s;
} Value;

typedef enum { PH_INSTANTIATED, PH_INIT, PH_STEP, PH_TERMINATED, PH_ERROR } Phase;

/* What model_get / model_set return. */
enum { R_OK = 0, R_UNKNOWN, R_NOT_SETTABLE, R_RANGE };

#define STR_CAPACITY 128

/* ---------------------------------------------------------------------------- models -- */

#if defined(MODEL_VANDERPOL)
#define MODEL_NAME "VanDerPol"
#define MODEL_TOKEN "{E726F194-EE76-4C10-A3EE-C0AB495A86CE}"
#define MODEL_TAG 1u
#define MODEL_FIELDS double x0, x1, mu, u;
#elif defined(MODEL_DAHLQUIST)
#define MODEL_NAME "Dahlquist"
#define MODEL_TOKEN "{21BAF27C-890B-4B94-B5D5-2DEF5C0D39D3}"
#define MODEL_TAG 2u
#define MODEL_FIELDS double x, k;
#elif defined(MODEL_BOUNCINGBALL)
#define MODEL_NAME "BouncingBall"
#define MODEL_TOKEN "{8B32CD14-56D4-4959-99E5-26EA7012CA7E}"
#define MODEL_TAG 3u
#define MODEL_FIELDS double h, v, g, e;
#define V_MIN 0.1
#elif defined(MODEL_STAIR)
#define MODEL_NAME "Stair"
#define MODEL_TOKEN "{C4D1954E-3244-4A9B-AF8B-D432D848E1BD}"
#define MODEL_TAG 4u
#define MODEL_FIELDS int32_t counter;
#define STAIR_MAX 10
#elif defined(MODEL_FEEDTHROUGH)
#define MODEL_NAME "Feedthrough"
#define MODEL_TOKEN "{B19BCFAE-89A1-42B7-99D1-C648B6EC365C}"
#define MODEL_TAG 5u
#define MODEL_FIELDS                                                                       \
    double fixed_parameter, tunable_parameter, f64_in;                                     \
    int32_t i32_in;                                                                        \
    bool bool_in;                                                                          \
    int64_t i64_in;                                                                        \
    uint64_t u64_in;                                                                       \
    float f32_in;                                                                          \
    char str_in[STR_CAPACITY];
#else
#error "define one of MODEL_VANDERPOL, MODEL_DAHLQUIST, MODEL_BOUNCINGBALL, MODEL_STAIR, MODEL_FEEDTHROUGH"
#endif

/* The complete model state: what an FMU state copies and serializes. */
typedef struct {
    double time;       /* the current time */
    double start_time; /* from setupExperiment / enterInitializationMode */
    long long ticks;   /* internal steps taken since the start time */
    int terminated;    /* the model ended the simulation (Stair) */
    MODEL_FIELDS
} Model;

typedef struct Instance Instance;
static void log_msg(Instance *inst, int status, const char *category, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 4, 5)))
#endif
    ;

/* Settability by phase: fixed parameters before the end of initialisation, tunable
 * parameters and inputs until termination. */
#define FIXED()                                                                            \
    if (ph != PH_INSTANTIATED && ph != PH_INIT) return R_NOT_SETTABLE
#define TUNABLE()                                                                          \
    if (ph == PH_TERMINATED) return R_NOT_SETTABLE
#define WANT(kind)                                                                         \
    if (k != (kind)) return R_UNKNOWN

static void model_start(Model *m) {
#if defined(MODEL_VANDERPOL)
    m->x0 = 2;
    m->x1 = 0;
    m->mu = 1;
    m->u = 0;
#elif defined(MODEL_DAHLQUIST)
    m->x = 1;
    m->k = 1;
#elif defined(MODEL_BOUNCINGBALL)
    m->h = 1;
    m->v = 0;
    m->g = -9.81;
    m->e = 0.7;
#elif defined(MODEL_STAIR)
    m->counter = 1;
#elif defined(MODEL_FEEDTHROUGH)
    m->fixed_parameter = 0;
    m->tunable_parameter = 0;
    m->f64_in = 0;
    m->i32_in = 0;
    m->bool_in = false;
    m->i64_in = 0;
    m->u64_in = 0;
    m->f32_in = 0;
    m->str_in[0] = '\0';
#endif
}

/* One internal step from m->time-ish to + DT; m->ticks is already the new tick count.
 * Returns 1 if the model ends the simulation at this tick. */
static int model_substep(Instance *inst, Model *m) {
    (void)inst;
#if defined(MODEL_VANDERPOL)
    double d0 = m->x1;
    double d1 = m->mu * (1 - m->x0 * m->x0) * m->x1 - m->x0 + m->u;
    m->x0 += DT * d0;
    m->x1 += DT * d1;
#elif defined(MODEL_DAHLQUIST)
    m->x += DT * (-m->k * m->x);
#elif defined(MODEL_BOUNCINGBALL)
    double dh = m->v, dv = m->g;
    m->h += DT * dh;
    m->v += DT * dv;
    if (m->h <= 0 && m->v < 0) {
        m->h = 0;
        m->v = -m->e * m->v;
        if (m->v < V_MIN) m->v = 0;
        log_msg(inst, S_OK, "logEvents", "bounce at t=%g: v=%g", m->start_time + m->ticks * DT,
                m->v);
    }
#elif defined(MODEL_STAIR)
    if (m->ticks % 1000 == 0) {
        m->counter++;
        log_msg(inst, S_OK, "logEvents", "time event at t=%g: counter=%d",
                m->start_time + m->ticks * DT, (int)m->counter);
        if (m->counter >= STAIR_MAX) return 1;
    }
#elif defined(MODEL_FEEDTHROUGH)
    (void)m;
#endif
    return 0;
}

static int model_get(const Model *m, unsigned vr, Kind k, Value *out) {
    if (vr == 0) { /* time, in every model */
        WANT(K_F64);
        out->f64 = m->time;
        return R_OK;
    }
    switch (vr) {
#if defined(MODEL_VANDERPOL)
    case 1: WANT(K_F64); out->f64 = m->x0; return R_OK;
    case 2: WANT(K_F64); out->f64 = m->x1; return R_OK; /* der(x0) */
    case 3: WANT(K_F64); out->f64 = m->x1; return R_OK;
    case 4: WANT(K_F64); out->f64 = m->mu * (1 - m->x0 * m->x0) * m->x1 - m->x0 + m->u; return R_OK;
    case 5: WANT(K_F64); out->f64 = m->mu; return R_OK;
    case 6: WANT(K_F64); out->f64 = m->u; return R_OK;
#elif defined(MODEL_DAHLQUIST)
    case 1: WANT(K_F64); out->f64 = m->x; return R_OK;
    case 2: WANT(K_F64); out->f64 = -m->k * m->x; return R_OK; /* der(x) */
    case 3: WANT(K_F64); out->f64 = m->k; return R_OK;
#elif defined(MODEL_BOUNCINGBALL)
    case 1: WANT(K_F64); out->f64 = m->h; return R_OK;
    case 2: WANT(K_F64); out->f64 = m->v; return R_OK; /* der(h) */
    case 3: WANT(K_F64); out->f64 = m->v; return R_OK;
    case 4: WANT(K_F64); out->f64 = m->g; return R_OK; /* der(v) */
    case 5: WANT(K_F64); out->f64 = m->g; return R_OK;
    case 6: WANT(K_F64); out->f64 = m->e; return R_OK;
    case 7: WANT(K_F64); out->f64 = V_MIN; return R_OK;
#elif defined(MODEL_STAIR)
    case 1: WANT(K_I32); out->i32 = m->counter; return R_OK;
#elif defined(MODEL_FEEDTHROUGH)
    case 1: WANT(K_F64); out->f64 = m->fixed_parameter; return R_OK;
    case 2: WANT(K_F64); out->f64 = m->tunable_parameter; return R_OK;
    case 3: case 4: WANT(K_F64); out->f64 = m->f64_in; return R_OK;
    case 5: case 6: WANT(K_I32); out->i32 = m->i32_in; return R_OK;
    case 7: case 8: WANT(K_BOOL); out->b = m->bool_in; return R_OK;
#if FMI_VERSION == 3
    case 9: case 10: WANT(K_I64); out->i64 = m->i64_in; return R_OK;
    case 11: case 12: WANT(K_U64); out->u64 = m->u64_in; return R_OK;
    case 13: WANT(K_F32); out->f32 = m->f32_in; return R_OK;
    case 14: WANT(K_STR); out->s = m->str_in; return R_OK;
#endif
#endif
    default: return R_UNKNOWN;
    }
}

static int model_set(Model *m, unsigned vr, Kind k, const Value *in, Phase ph) {
    switch (vr) {
#if defined(MODEL_VANDERPOL)
    case 5: WANT(K_F64); FIXED(); m->mu = in->f64; return R_OK;
    case 6: WANT(K_F64); TUNABLE(); m->u = in->f64; return R_OK;
#elif defined(MODEL_DAHLQUIST)
    case 3: WANT(K_F64); FIXED(); m->k = in->f64; return R_OK;
#elif defined(MODEL_BOUNCINGBALL)
    case 5: WANT(K_F64); FIXED(); m->g = in->f64; return R_OK;
    case 6:
        WANT(K_F64);
        TUNABLE();
        if (!(in->f64 >= 0.5 && in->f64 <= 1)) return R_RANGE;
        m->e = in->f64;
        return R_OK;
#elif defined(MODEL_FEEDTHROUGH)
    case 1: WANT(K_F64); FIXED(); m->fixed_parameter = in->f64; return R_OK;
    case 2: WANT(K_F64); TUNABLE(); m->tunable_parameter = in->f64; return R_OK;
    case 3: WANT(K_F64); TUNABLE(); m->f64_in = in->f64; return R_OK;
    case 5: WANT(K_I32); TUNABLE(); m->i32_in = in->i32; return R_OK;
    case 7: WANT(K_BOOL); TUNABLE(); m->bool_in = in->b; return R_OK;
#if FMI_VERSION == 3
    case 9: WANT(K_I64); TUNABLE(); m->i64_in = in->i64; return R_OK;
    case 11: WANT(K_U64); TUNABLE(); m->u64_in = in->u64; return R_OK;
    case 13: WANT(K_F32); TUNABLE(); m->f32_in = in->f32; return R_OK;
    case 14:
        WANT(K_STR);
        TUNABLE();
        if (!in->s) return R_RANGE;
        snprintf(m->str_in, sizeof m->str_in, "%s", in->s);
        return R_OK;
#endif
#endif
    default: {
        Value ignored;
        /* A known variable that is not settable (time, outputs, locals, constants). */
        (void)in;
        (void)ph;
        return model_get(m, vr, k, &ignored) == R_OK ? R_NOT_SETTABLE : R_UNKNOWN;
    }
    }
}

/* ------------------------------------------------------------------------- instance -- */

struct Instance {
    char *name;
    int logging;
    Phase phase;
#if FMI_VERSION == 2
    fmi2CallbackLogger logger;
    fmi2ComponentEnvironment env;
#else
    fmi3LogMessageCallback logger;
    fmi3InstanceEnvironment env;
#endif
    char str_out[STR_CAPACITY]; /* FMI 3.0 fmi3GetString's value, valid until the next call */
    Model m;
};

/* Logs `fmt` if logging is on, or if the status is Discard or worse, or if it is the model's
 * end of the simulation (category logTerminate: FMI 3.0's terminateSimulation, status OK). */
static void log_msg(Instance *inst, int status, const char *category, const char *fmt, ...) {
    char buf[512];
    va_list ap;
    if (!inst || !inst->logger) return;
    if (!inst->logging && status < S_DISCARD && strcmp(category, "logTerminate") != 0) return;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
#if FMI_VERSION == 2
    inst->logger(inst->env, inst->name, (fmi2Status)status, category, "%s", buf);
#else
    inst->logger(inst->env, (fmi3Status)status, category, buf);
#endif
}

static const char *kind_name(Kind k) {
    switch (k) {
#if FMI_VERSION == 2
    case K_F64: return "Real";
    case K_I32: return "Integer";
#else
    case K_F64: return "Float64";
    case K_I32: return "Int32";
#endif
    case K_I64: return "Int64";
    case K_U64: return "UInt64";
    case K_BOOL: return "Boolean";
    case K_F32: return "Float32";
    case K_STR: return "String";
    }
    return "?";
}

static char *copy_string(const char *s) {
    char *d = (char *)malloc(strlen(s) + 1);
    if (d) strcpy(d, s);
    return d;
}

static Instance *new_instance(const char *name) {
    Instance *inst = (Instance *)calloc(1, sizeof(Instance));
    if (!inst) return NULL;
    inst->name = copy_string(name ? name : MODEL_NAME);
    if (!inst->name) {
        free(inst);
        return NULL;
    }
    inst->phase = PH_INSTANTIATED;
    model_start(&inst->m);
    return inst;
}

static void free_instance(Instance *inst) {
    if (!inst) return;
    free(inst->name);
    free(inst);
}

/* The instance for call `fn`, or NULL (logged) if it may not be called now. */
static Instance *usable(void *c, const char *fn) {
    Instance *inst = (Instance *)c;
    if (!inst) return NULL;
    if (inst->phase == PH_ERROR) {
        log_msg(inst, S_ERROR, "logStatusError", "%s: the instance is in the error state", fn);
        return NULL;
    }
    return inst;
}

static int fail(Instance *inst, const char *fn, const char *what) {
    log_msg(inst, S_ERROR, "logStatusError", "%s: %s", fn, what);
    return S_ERROR;
}

static int setup(Instance *inst, double start_time) {
    inst->m.start_time = start_time;
    inst->m.time = start_time;
    inst->m.ticks = 0;
    return S_OK;
}

static int enter_init(Instance *inst, const char *fn) {
    if (inst->phase != PH_INSTANTIATED) return fail(inst, fn, "not in the Instantiated state");
    inst->phase = PH_INIT;
    return S_OK;
}

static int exit_init(Instance *inst, const char *fn) {
    if (inst->phase != PH_INIT) return fail(inst, fn, "not in Initialization Mode");
    inst->phase = PH_STEP;
    return S_OK;
}

static int get_values(Instance *inst, const char *fn, const unsigned *vr, size_t nvr, Kind k,
                      Value *out) {
    size_t i;
    for (i = 0; i < nvr; i++) {
        if (model_get(&inst->m, vr[i], k, &out[i]) != R_OK) {
            log_msg(inst, S_ERROR, "logStatusError", "%s: no %s variable has value reference %u",
                    fn, kind_name(k), vr[i]);
            return S_ERROR;
        }
    }
    return S_OK;
}

static int set_values(Instance *inst, const char *fn, const unsigned *vr, size_t nvr, Kind k,
                      const Value *in) {
    size_t i;
    for (i = 0; i < nvr; i++) {
        switch (model_set(&inst->m, vr[i], k, &in[i], inst->phase)) {
        case R_OK: break;
        case R_NOT_SETTABLE:
            log_msg(inst, S_ERROR, "logStatusError",
                    "%s: the variable with value reference %u cannot be set now", fn, vr[i]);
            return S_ERROR;
        case R_RANGE:
            log_msg(inst, S_ERROR, "logStatusError",
                    "%s: the value for value reference %u is out of range", fn, vr[i]);
            return S_ERROR;
        default:
            log_msg(inst, S_ERROR, "logStatusError", "%s: no %s variable has value reference %u",
                    fn, kind_name(k), vr[i]);
            return S_ERROR;
        }
    }
    return S_OK;
}

/* Get/set through a Value buffer; GETSET_BUF values at a time. */
#define GETSET_BUF 64

/* How the end of the simulation is logged: FMI 2.0 returns fmi2Discard, FMI 3.0 fmi3OK with
 * terminateSimulation = true. */
#if FMI_VERSION == 2
#define END_STATUS S_DISCARD
#define END_CATEGORY "logStatusDiscard"
#else
#define END_STATUS S_OK
#define END_CATEGORY "logTerminate"
#endif

/* The shared doStep: `*terminate` is set when the model ends (or has ended) the simulation;
 * the caller turns that into fmi2Discard / terminateSimulation. */
static int do_step(Instance *inst, const char *fn, double t, double h, int *terminate) {
    Model *m = &inst->m;
    long long n, i;
    *terminate = 0;
    if (inst->phase != PH_STEP) return fail(inst, fn, "not in Step Mode (initialise first)");
    if (m->terminated) {
        *terminate = 1;
        log_msg(inst, END_STATUS, END_CATEGORY,
                "%s at t=%g: " MODEL_NAME " ended the simulation at t=%g", fn, t, m->time);
        return S_OK;
    }
    if (fabs(t - m->time) > 1e-9 * fmax(1.0, fabs(t))) {
        log_msg(inst, S_ERROR, "logStatusError",
                "%s: currentCommunicationPoint %.17g is not the FMU's time %.17g", fn, t, m->time);
        return S_ERROR;
    }
    n = llround(h / DT);
    if (!(h > 0) || n < 1 || fabs((double)n * DT - h) > 1e-9 * h) {
        log_msg(inst, S_ERROR, "logStatusError",
                "%s: communicationStepSize %g is not a positive integer multiple of the internal "
                "step %g",
                fn, h, DT);
        return S_ERROR;
    }
    for (i = 0; i < n; i++) {
        m->ticks++;
        if (model_substep(inst, m)) {
            m->terminated = 1;
            break;
        }
    }
    m->time = (i >= n - 1) ? t + h : m->start_time + (double)m->ticks * DT;
    if (m->terminated) {
        *terminate = 1;
        log_msg(inst, END_STATUS, END_CATEGORY,
                "%s at t=%g with h=%g: " MODEL_NAME " ends the simulation at t=%g", fn, t, h,
                m->time);
    }
    return S_OK;
}

/* FMU states: heap copies of Model; serialized as a header plus the struct's bytes. */
typedef struct {
    char magic[4];
    uint32_t fmi_version;
    uint32_t size;
    uint32_t tag;
} StateHeader;

static int get_state(Instance *inst, const char *fn, void **state) {
    Model *s;
    if (!state) return fail(inst, fn, "FMUState is NULL");
    s = (Model *)(*state ? *state : malloc(sizeof(Model)));
    if (!s) return fail(inst, fn, "out of memory");
    memcpy(s, &inst->m, sizeof(Model));
    *state = s;
    return S_OK;
}

static int set_state(Instance *inst, const char *fn, void *state) {
    if (!state) return fail(inst, fn, "FMUState is NULL");
    memcpy(&inst->m, state, sizeof(Model));
    return S_OK;
}

static int free_state(void **state) {
    if (state && *state) {
        free(*state);
        *state = NULL;
    }
    return S_OK;
}

static size_t serialized_size(void) { return sizeof(StateHeader) + sizeof(Model); }

static int serialize_state(Instance *inst, const char *fn, void *state, void *out, size_t size) {
    StateHeader hdr;
    if (!state || !out) return fail(inst, fn, "FMUState or buffer is NULL");
    if (size < serialized_size()) return fail(inst, fn, "the buffer is too small");
    memcpy(hdr.magic, "LSFM", 4);
    hdr.fmi_version = FMI_VERSION;
    hdr.size = (uint32_t)sizeof(Model);
    hdr.tag = MODEL_TAG;
    memcpy(out, &hdr, sizeof hdr);
    memcpy((char *)out + sizeof hdr, state, sizeof(Model));
    return S_OK;
}

static int deserialize_state(Instance *inst, const char *fn, const void *in, size_t size,
                             void **state) {
    StateHeader hdr;
    Model *s;
    if (!in || !state) return fail(inst, fn, "buffer or FMUState is NULL");
    if (size != serialized_size()) {
        log_msg(inst, S_ERROR, "logStatusError", "%s: %zu bytes, but a " MODEL_NAME
                " state has %zu", fn, size, serialized_size());
        return S_ERROR;
    }
    memcpy(&hdr, in, sizeof hdr);
    if (memcmp(hdr.magic, "LSFM", 4) != 0 || hdr.fmi_version != FMI_VERSION ||
        hdr.size != sizeof(Model) || hdr.tag != MODEL_TAG)
        return fail(inst, fn, "the bytes are not a serialized " MODEL_NAME " state");
    s = (Model *)(*state ? *state : malloc(sizeof(Model)));
    if (!s) return fail(inst, fn, "out of memory");
    memcpy(s, (const char *)in + sizeof hdr, sizeof(Model));
    *state = s;
    return S_OK;
}

/* ========================================================================== FMI 2.0 == */
#if FMI_VERSION == 2

#define INST(fn)                                                                           \
    Instance *inst = usable(c, fn);                                                        \
    if (!inst) return fmi2Error

const char *fmi2GetTypesPlatform(void) { return "default"; }
const char *fmi2GetVersion(void) { return "2.0"; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[]) {
    INST("fmi2SetDebugLogging");
    (void)nCategories;
    (void)categories;
    inst->logging = loggingOn != 0;
    return fmi2OK;
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation,
                              const fmi2CallbackFunctions *functions, fmi2Boolean visible,
                              fmi2Boolean loggingOn) {
    Instance *inst;
    (void)fmuResourceLocation;
    (void)visible;
    if (!functions || !functions->logger) return NULL;
    if (fmuType != fmi2CoSimulation) {
        functions->logger(functions->componentEnvironment, instanceName, fmi2Error,
                          "logStatusError", MODEL_NAME " is a co-simulation FMU only");
        return NULL;
    }
    if (!fmuGUID || strcmp(fmuGUID, MODEL_TOKEN) != 0) {
        functions->logger(functions->componentEnvironment, instanceName, fmi2Error,
                          "logStatusError", MODEL_NAME ": wrong GUID \"%s\" (expected \"%s\")",
                          fmuGUID ? fmuGUID : "(null)", MODEL_TOKEN);
        return NULL;
    }
    inst = new_instance(instanceName);
    if (!inst) return NULL;
    inst->logger = functions->logger;
    inst->env = functions->componentEnvironment;
    inst->logging = loggingOn != 0;
    return inst;
}

void fmi2FreeInstance(fmi2Component c) { free_instance((Instance *)c); }

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined,
                               fmi2Real stopTime) {
    INST("fmi2SetupExperiment");
    (void)toleranceDefined;
    (void)tolerance;
    (void)stopTimeDefined;
    (void)stopTime;
    if (inst->phase != PH_INSTANTIATED)
        return (fmi2Status)fail(inst, "fmi2SetupExperiment", "not in the Instantiated state");
    return (fmi2Status)setup(inst, startTime);
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    INST("fmi2EnterInitializationMode");
    return (fmi2Status)enter_init(inst, "fmi2EnterInitializationMode");
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    INST("fmi2ExitInitializationMode");
    return (fmi2Status)exit_init(inst, "fmi2ExitInitializationMode");
}

fmi2Status fmi2Terminate(fmi2Component c) {
    INST("fmi2Terminate");
    inst->phase = PH_TERMINATED;
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component c) {
    INST("fmi2Reset");
    memset(&inst->m, 0, sizeof inst->m);
    model_start(&inst->m);
    inst->phase = PH_INSTANTIATED;
    return fmi2OK;
}

#define FMI2_GET(NAME, T, KIND, FIELD)                                                     \
    fmi2Status fmi2Get##NAME(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,  \
                             T value[]) {                                                  \
        Value buf[GETSET_BUF];                                                             \
        size_t i, j, n;                                                                    \
        INST("fmi2Get" #NAME);                                                             \
        for (i = 0; i < nvr; i += n) {                                                     \
            n = nvr - i < GETSET_BUF ? nvr - i : GETSET_BUF;                               \
            if (get_values(inst, "fmi2Get" #NAME, vr + i, n, KIND, buf) != S_OK)           \
                return fmi2Error;                                                          \
            for (j = 0; j < n; j++) value[i + j] = (T)buf[j].FIELD;                        \
        }                                                                                  \
        return fmi2OK;                                                                     \
    }
#define FMI2_SET(NAME, T, KIND, FIELD, CONV)                                               \
    fmi2Status fmi2Set##NAME(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,  \
                             const T value[]) {                                            \
        Value buf[GETSET_BUF];                                                             \
        size_t i, j, n;                                                                    \
        INST("fmi2Set" #NAME);                                                             \
        for (i = 0; i < nvr; i += n) {                                                     \
            n = nvr - i < GETSET_BUF ? nvr - i : GETSET_BUF;                               \
            for (j = 0; j < n; j++) buf[j].FIELD = CONV(value[i + j]);                     \
            if (set_values(inst, "fmi2Set" #NAME, vr + i, n, KIND, buf) != S_OK)           \
                return fmi2Error;                                                          \
        }                                                                                  \
        return fmi2OK;                                                                     \
    }
#define AS_IS(x) (x)
#define AS_BOOL(x) ((x) != 0)
FMI2_GET(Real, fmi2Real, K_F64, f64)
FMI2_GET(Integer, fmi2Integer, K_I32, i32)
FMI2_GET(Boolean, fmi2Boolean, K_BOOL, b)
FMI2_GET(String, fmi2String, K_STR, s)
FMI2_SET(Real, fmi2Real, K_F64, f64, AS_IS)
FMI2_SET(Integer, fmi2Integer, K_I32, i32, AS_IS)
FMI2_SET(Boolean, fmi2Boolean, K_BOOL, b, AS_BOOL)
FMI2_SET(String, fmi2String, K_STR, s, AS_IS)

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    INST("fmi2GetFMUstate");
    return (fmi2Status)get_state(inst, "fmi2GetFMUstate", FMUstate);
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate) {
    INST("fmi2SetFMUstate");
    return (fmi2Status)set_state(inst, "fmi2SetFMUstate", FMUstate);
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    (void)c;
    return (fmi2Status)free_state(FMUstate);
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t *size) {
    INST("fmi2SerializedFMUstateSize");
    (void)FMUstate;
    if (!size) return (fmi2Status)fail(inst, "fmi2SerializedFMUstateSize", "size is NULL");
    *size = serialized_size();
    return fmi2OK;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate,
                                 fmi2Byte serializedState[], size_t size) {
    INST("fmi2SerializeFMUstate");
    return (fmi2Status)serialize_state(inst, "fmi2SerializeFMUstate", FMUstate, serializedState,
                                       size);
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[], size_t size,
                                   fmi2FMUstate *FMUstate) {
    INST("fmi2DeSerializeFMUstate");
    return (fmi2Status)deserialize_state(inst, "fmi2DeSerializeFMUstate", serializedState, size,
                                         FMUstate);
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[],
                                        size_t nUnknown, const fmi2ValueReference vKnown_ref[],
                                        size_t nKnown, const fmi2Real dvKnown[],
                                        fmi2Real dvUnknown[]) {
    INST("fmi2GetDirectionalDerivative");
    (void)vUnknown_ref;
    (void)nUnknown;
    (void)vKnown_ref;
    (void)nKnown;
    (void)dvKnown;
    (void)dvUnknown;
    return (fmi2Status)fail(inst, "fmi2GetDirectionalDerivative", "not provided");
}

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[]) {
    INST("fmi2SetRealInputDerivatives");
    (void)vr;
    (void)nvr;
    (void)order;
    (void)value;
    return (fmi2Status)fail(inst, "fmi2SetRealInputDerivatives", "not provided");
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[],
                                        size_t nvr, const fmi2Integer order[], fmi2Real value[]) {
    INST("fmi2GetRealOutputDerivatives");
    (void)vr;
    (void)nvr;
    (void)order;
    (void)value;
    return (fmi2Status)fail(inst, "fmi2GetRealOutputDerivatives", "not provided");
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint,
                      fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    int terminate, s;
    INST("fmi2DoStep");
    (void)noSetFMUStatePriorToCurrentPoint;
    s = do_step(inst, "fmi2DoStep", currentCommunicationPoint, communicationStepSize, &terminate);
    if (s == S_ERROR) return fmi2Error;
    return terminate ? fmi2Discard : fmi2OK;
}

fmi2Status fmi2CancelStep(fmi2Component c) {
    INST("fmi2CancelStep");
    return (fmi2Status)fail(inst, "fmi2CancelStep", "doStep never returns fmi2Pending");
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value) {
    INST("fmi2GetStatus");
    if (s != fmi2DoStepStatus || !value) return fmi2Discard;
    *value = inst->m.terminated ? fmi2Discard : fmi2OK;
    return fmi2OK;
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value) {
    INST("fmi2GetRealStatus");
    if (s != fmi2LastSuccessfulTime || !value) return fmi2Discard;
    *value = inst->m.time;
    return fmi2OK;
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value) {
    INST("fmi2GetIntegerStatus");
    (void)s;
    (void)value;
    return fmi2Discard;
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value) {
    INST("fmi2GetBooleanStatus");
    if (s != fmi2Terminated || !value) return fmi2Discard;
    *value = inst->m.terminated ? fmi2True : fmi2False;
    return fmi2OK;
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value) {
    INST("fmi2GetStringStatus");
    (void)s;
    (void)value;
    return fmi2Discard;
}

/* ========================================================================== FMI 3.0 == */
#else

#define INST(fn)                                                                           \
    Instance *inst = usable(instance, fn);                                                 \
    if (!inst) return fmi3Error

const char *fmi3GetVersion(void) { return "3.0"; }

fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean loggingOn, size_t nCategories,
                               const fmi3String categories[]) {
    INST("fmi3SetDebugLogging");
    (void)nCategories;
    (void)categories;
    inst->logging = loggingOn;
    return fmi3OK;
}

fmi3Instance fmi3InstantiateCoSimulation(
    fmi3String instanceName, fmi3String instantiationToken, fmi3String resourcePath,
    fmi3Boolean visible, fmi3Boolean loggingOn, fmi3Boolean eventModeUsed,
    fmi3Boolean earlyReturnAllowed, const fmi3ValueReference requiredIntermediateVariables[],
    size_t nRequiredIntermediateVariables, fmi3InstanceEnvironment instanceEnvironment,
    fmi3LogMessageCallback logMessage, fmi3IntermediateUpdateCallback intermediateUpdate) {
    Instance *inst;
    char msg[256];
    (void)resourcePath;
    (void)visible;
    (void)earlyReturnAllowed;
    (void)requiredIntermediateVariables;
    (void)nRequiredIntermediateVariables;
    (void)intermediateUpdate;
    if (!instantiationToken || strcmp(instantiationToken, MODEL_TOKEN) != 0) {
        if (logMessage) {
            snprintf(msg, sizeof msg,
                     MODEL_NAME ": wrong instantiationToken \"%s\" (expected \"%s\")",
                     instantiationToken ? instantiationToken : "(null)", MODEL_TOKEN);
            logMessage(instanceEnvironment, fmi3Error, "logStatusError", msg);
        }
        return NULL;
    }
    if (eventModeUsed) {
        if (logMessage)
            logMessage(instanceEnvironment, fmi3Error, "logStatusError",
                       MODEL_NAME " has no Event Mode (hasEventMode is false)");
        return NULL;
    }
    inst = new_instance(instanceName);
    if (!inst) return NULL;
    inst->logger = logMessage;
    inst->env = instanceEnvironment;
    inst->logging = loggingOn;
    return inst;
}

void fmi3FreeInstance(fmi3Instance instance) { free_instance((Instance *)instance); }

fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean toleranceDefined,
                                       fmi3Float64 tolerance, fmi3Float64 startTime,
                                       fmi3Boolean stopTimeDefined, fmi3Float64 stopTime) {
    INST("fmi3EnterInitializationMode");
    (void)toleranceDefined;
    (void)tolerance;
    (void)stopTimeDefined;
    (void)stopTime;
    if (enter_init(inst, "fmi3EnterInitializationMode") != S_OK) return fmi3Error;
    return (fmi3Status)setup(inst, startTime);
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance instance) {
    INST("fmi3ExitInitializationMode");
    return (fmi3Status)exit_init(inst, "fmi3ExitInitializationMode");
}

fmi3Status fmi3EnterEventMode(fmi3Instance instance) {
    INST("fmi3EnterEventMode");
    return (fmi3Status)fail(inst, "fmi3EnterEventMode", "the FMU has no Event Mode");
}

fmi3Status fmi3Terminate(fmi3Instance instance) {
    INST("fmi3Terminate");
    inst->phase = PH_TERMINATED;
    return fmi3OK;
}

fmi3Status fmi3Reset(fmi3Instance instance) {
    INST("fmi3Reset");
    memset(&inst->m, 0, sizeof inst->m);
    model_start(&inst->m);
    inst->phase = PH_INSTANTIATED;
    return fmi3OK;
}

#define FMI3_GET(NAME, T, KIND, FIELD)                                                     \
    fmi3Status fmi3Get##NAME(fmi3Instance instance, const fmi3ValueReference vr[],        \
                             size_t nvr, T values[], size_t nValues) {                     \
        Value buf[GETSET_BUF];                                                             \
        size_t i, j, n;                                                                    \
        INST("fmi3Get" #NAME);                                                             \
        if (nValues != nvr)                                                                \
            return (fmi3Status)fail(inst, "fmi3Get" #NAME, "nValues != nValueReferences"); \
        for (i = 0; i < nvr; i += n) {                                                     \
            n = nvr - i < GETSET_BUF ? nvr - i : GETSET_BUF;                               \
            if (get_values(inst, "fmi3Get" #NAME, vr + i, n, KIND, buf) != S_OK)           \
                return fmi3Error;                                                          \
            for (j = 0; j < n; j++) values[i + j] = (T)buf[j].FIELD;                       \
        }                                                                                  \
        return fmi3OK;                                                                     \
    }
#define FMI3_SET(NAME, T, KIND, FIELD)                                                     \
    fmi3Status fmi3Set##NAME(fmi3Instance instance, const fmi3ValueReference vr[],        \
                             size_t nvr, const T values[], size_t nValues) {               \
        Value buf[GETSET_BUF];                                                             \
        size_t i, j, n;                                                                    \
        INST("fmi3Set" #NAME);                                                             \
        if (nValues != nvr)                                                                \
            return (fmi3Status)fail(inst, "fmi3Set" #NAME, "nValues != nValueReferences"); \
        for (i = 0; i < nvr; i += n) {                                                     \
            n = nvr - i < GETSET_BUF ? nvr - i : GETSET_BUF;                               \
            for (j = 0; j < n; j++) buf[j].FIELD = values[i + j];                          \
            if (set_values(inst, "fmi3Set" #NAME, vr + i, n, KIND, buf) != S_OK)           \
                return fmi3Error;                                                          \
        }                                                                                  \
        return fmi3OK;                                                                     \
    }
/* Types no model has: every value reference is unknown. */
#define FMI3_NONE(NAME, T)                                                                 \
    fmi3Status fmi3Get##NAME(fmi3Instance instance, const fmi3ValueReference vr[],        \
                             size_t nvr, T values[], size_t nValues) {                     \
        INST("fmi3Get" #NAME);                                                             \
        (void)values;                                                                      \
        (void)nValues;                                                                     \
        if (nvr == 0) return fmi3OK;                                                       \
        log_msg(inst, S_ERROR, "logStatusError",                                           \
                "fmi3Get" #NAME ": no " #NAME " variable has value reference %u", vr[0]);  \
        return fmi3Error;                                                                  \
    }                                                                                      \
    fmi3Status fmi3Set##NAME(fmi3Instance instance, const fmi3ValueReference vr[],        \
                             size_t nvr, const T values[], size_t nValues) {               \
        INST("fmi3Set" #NAME);                                                             \
        (void)values;                                                                      \
        (void)nValues;                                                                     \
        if (nvr == 0) return fmi3OK;                                                       \
        log_msg(inst, S_ERROR, "logStatusError",                                           \
                "fmi3Set" #NAME ": no " #NAME " variable has value reference %u", vr[0]);  \
        return fmi3Error;                                                                  \
    }
FMI3_GET(Float64, fmi3Float64, K_F64, f64)
FMI3_SET(Float64, fmi3Float64, K_F64, f64)
FMI3_GET(Float32, fmi3Float32, K_F32, f32)
FMI3_SET(Float32, fmi3Float32, K_F32, f32)
FMI3_GET(Int32, fmi3Int32, K_I32, i32)
FMI3_SET(Int32, fmi3Int32, K_I32, i32)
FMI3_GET(Int64, fmi3Int64, K_I64, i64)
FMI3_SET(Int64, fmi3Int64, K_I64, i64)
FMI3_GET(UInt64, fmi3UInt64, K_U64, u64)
FMI3_SET(UInt64, fmi3UInt64, K_U64, u64)
FMI3_GET(Boolean, fmi3Boolean, K_BOOL, b)
FMI3_SET(Boolean, fmi3Boolean, K_BOOL, b)
FMI3_SET(String, fmi3String, K_STR, s)
FMI3_NONE(Int8, fmi3Int8)
FMI3_NONE(UInt8, fmi3UInt8)
FMI3_NONE(Int16, fmi3Int16)
FMI3_NONE(UInt16, fmi3UInt16)
FMI3_NONE(UInt32, fmi3UInt32)

/* Strings: the value stays valid until the next call on the instance (a copy). */
fmi3Status fmi3GetString(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                         fmi3String values[], size_t nValues) {
    Value v;
    size_t i;
    INST("fmi3GetString");
    if (nValues != nvr)
        return (fmi3Status)fail(inst, "fmi3GetString", "nValues != nValueReferences");
    for (i = 0; i < nvr; i++) {
        if (get_values(inst, "fmi3GetString", vr + i, 1, K_STR, &v) != S_OK) return fmi3Error;
        snprintf(inst->str_out, sizeof inst->str_out, "%s", v.s);
        values[i] = inst->str_out;
    }
    return fmi3OK;
}

fmi3Status fmi3GetBinary(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                         size_t valueSizes[], fmi3Binary values[], size_t nValues) {
    INST("fmi3GetBinary");
    (void)valueSizes;
    (void)values;
    (void)nValues;
    if (nvr == 0) return fmi3OK;
    log_msg(inst, S_ERROR, "logStatusError",
            "fmi3GetBinary: no Binary variable has value reference %u", vr[0]);
    return fmi3Error;
}

fmi3Status fmi3SetBinary(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                         const size_t valueSizes[], const fmi3Binary values[], size_t nValues) {
    INST("fmi3SetBinary");
    (void)valueSizes;
    (void)values;
    (void)nValues;
    if (nvr == 0) return fmi3OK;
    log_msg(inst, S_ERROR, "logStatusError",
            "fmi3SetBinary: no Binary variable has value reference %u", vr[0]);
    return fmi3Error;
}

fmi3Status fmi3GetFMUState(fmi3Instance instance, fmi3FMUState *FMUState) {
    INST("fmi3GetFMUState");
    return (fmi3Status)get_state(inst, "fmi3GetFMUState", FMUState);
}

fmi3Status fmi3SetFMUState(fmi3Instance instance, fmi3FMUState FMUState) {
    INST("fmi3SetFMUState");
    return (fmi3Status)set_state(inst, "fmi3SetFMUState", FMUState);
}

fmi3Status fmi3FreeFMUState(fmi3Instance instance, fmi3FMUState *FMUState) {
    (void)instance;
    return (fmi3Status)free_state(FMUState);
}

fmi3Status fmi3SerializedFMUStateSize(fmi3Instance instance, fmi3FMUState FMUState,
                                      size_t *size) {
    INST("fmi3SerializedFMUStateSize");
    (void)FMUState;
    if (!size) return (fmi3Status)fail(inst, "fmi3SerializedFMUStateSize", "size is NULL");
    *size = serialized_size();
    return fmi3OK;
}

fmi3Status fmi3SerializeFMUState(fmi3Instance instance, fmi3FMUState FMUState,
                                 fmi3Byte serializedState[], size_t size) {
    INST("fmi3SerializeFMUState");
    return (fmi3Status)serialize_state(inst, "fmi3SerializeFMUState", FMUState, serializedState,
                                       size);
}

fmi3Status fmi3DeserializeFMUState(fmi3Instance instance, const fmi3Byte serializedState[],
                                   size_t size, fmi3FMUState *FMUState) {
    INST("fmi3DeserializeFMUState");
    return (fmi3Status)deserialize_state(inst, "fmi3DeserializeFMUState", serializedState, size,
                                         FMUState);
}

fmi3Status fmi3EnterStepMode(fmi3Instance instance) {
    INST("fmi3EnterStepMode");
    return (fmi3Status)fail(inst, "fmi3EnterStepMode",
                            "the FMU has no Event Mode (it is in Step Mode after initialisation)");
}

fmi3Status fmi3GetOutputDerivatives(fmi3Instance instance, const fmi3ValueReference vr[],
                                    size_t nvr, const fmi3Int32 orders[], fmi3Float64 values[],
                                    size_t nValues) {
    INST("fmi3GetOutputDerivatives");
    (void)vr;
    (void)nvr;
    (void)orders;
    (void)values;
    (void)nValues;
    return (fmi3Status)fail(inst, "fmi3GetOutputDerivatives", "not provided");
}

fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 currentCommunicationPoint,
                      fmi3Float64 communicationStepSize,
                      fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                      fmi3Boolean *eventHandlingNeeded, fmi3Boolean *terminateSimulation,
                      fmi3Boolean *earlyReturn, fmi3Float64 *lastSuccessfulTime) {
    int terminate, s;
    INST("fmi3DoStep");
    (void)noSetFMUStatePriorToCurrentPoint;
    s = do_step(inst, "fmi3DoStep", currentCommunicationPoint, communicationStepSize,
                &terminate);
    if (eventHandlingNeeded) *eventHandlingNeeded = false;
    if (earlyReturn) *earlyReturn = false;
    if (terminateSimulation) *terminateSimulation = terminate != 0;
    if (lastSuccessfulTime) *lastSuccessfulTime = inst->m.time;
    if (s == S_ERROR) return fmi3Error;
    return fmi3OK; /* also when terminating: terminateSimulation says it */
}

/* The rest of the FMI 3.0 API: exported (an FMI 3.0 binary has every function), not
 * provided. The (void) casts only silence unused-parameter warnings. */
static fmi3Status not_provided(fmi3Instance instance, const char *fn) {
    INST(fn);
    return (fmi3Status)fail(inst, fn,
                            "not provided by " MODEL_NAME
                            " (a co-simulation FMU without Event Mode, clocks, "
                            "derivatives or dependency information)");
}
#define V(x) (void)(x)

fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName, fmi3String instantiationToken,
                                          fmi3String resourcePath, fmi3Boolean visible,
                                          fmi3Boolean loggingOn,
                                          fmi3InstanceEnvironment instanceEnvironment,
                                          fmi3LogMessageCallback logMessage) {
    V(instanceName), V(instantiationToken), V(resourcePath), V(visible), V(loggingOn);
    if (logMessage)
        logMessage(instanceEnvironment, fmi3Error, "logStatusError",
                   MODEL_NAME " is a co-simulation FMU only");
    return NULL;
}

fmi3Instance fmi3InstantiateScheduledExecution(
    fmi3String instanceName, fmi3String instantiationToken, fmi3String resourcePath,
    fmi3Boolean visible, fmi3Boolean loggingOn, fmi3InstanceEnvironment instanceEnvironment,
    fmi3LogMessageCallback logMessage, fmi3ClockUpdateCallback clockUpdate,
    fmi3LockPreemptionCallback lockPreemption, fmi3UnlockPreemptionCallback unlockPreemption) {
    V(instanceName), V(instantiationToken), V(resourcePath), V(visible), V(loggingOn);
    V(clockUpdate), V(lockPreemption), V(unlockPreemption);
    if (logMessage)
        logMessage(instanceEnvironment, fmi3Error, "logStatusError",
                   MODEL_NAME " is a co-simulation FMU only");
    return NULL;
}

fmi3Status fmi3GetClock(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                        fmi3Clock values[]) {
    V(vr), V(nvr), V(values);
    return not_provided(instance, "fmi3GetClock");
}

fmi3Status fmi3SetClock(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                        const fmi3Clock values[]) {
    V(vr), V(nvr), V(values);
    return not_provided(instance, "fmi3SetClock");
}

fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance instance,
                                               fmi3ValueReference valueReference,
                                               size_t *nDependencies) {
    V(valueReference), V(nDependencies);
    return not_provided(instance, "fmi3GetNumberOfVariableDependencies");
}

fmi3Status fmi3GetVariableDependencies(fmi3Instance instance, fmi3ValueReference dependent,
                                       size_t elementIndicesOfDependent[],
                                       fmi3ValueReference independents[],
                                       size_t elementIndicesOfIndependents[],
                                       fmi3DependencyKind dependencyKinds[],
                                       size_t nDependencies) {
    V(dependent), V(elementIndicesOfDependent), V(independents);
    V(elementIndicesOfIndependents), V(dependencyKinds), V(nDependencies);
    return not_provided(instance, "fmi3GetVariableDependencies");
}

fmi3Status fmi3GetDirectionalDerivative(fmi3Instance instance,
                                        const fmi3ValueReference unknowns[], size_t nUnknowns,
                                        const fmi3ValueReference knowns[], size_t nKnowns,
                                        const fmi3Float64 seed[], size_t nSeed,
                                        fmi3Float64 sensitivity[], size_t nSensitivity) {
    V(unknowns), V(nUnknowns), V(knowns), V(nKnowns), V(seed), V(nSeed);
    V(sensitivity), V(nSensitivity);
    return not_provided(instance, "fmi3GetDirectionalDerivative");
}

fmi3Status fmi3GetAdjointDerivative(fmi3Instance instance, const fmi3ValueReference unknowns[],
                                    size_t nUnknowns, const fmi3ValueReference knowns[],
                                    size_t nKnowns, const fmi3Float64 seed[], size_t nSeed,
                                    fmi3Float64 sensitivity[], size_t nSensitivity) {
    V(unknowns), V(nUnknowns), V(knowns), V(nKnowns), V(seed), V(nSeed);
    V(sensitivity), V(nSensitivity);
    return not_provided(instance, "fmi3GetAdjointDerivative");
}

fmi3Status fmi3EnterConfigurationMode(fmi3Instance instance) {
    return not_provided(instance, "fmi3EnterConfigurationMode");
}

fmi3Status fmi3ExitConfigurationMode(fmi3Instance instance) {
    return not_provided(instance, "fmi3ExitConfigurationMode");
}

fmi3Status fmi3GetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference vr[],
                                  size_t nvr, fmi3Float64 intervals[],
                                  fmi3IntervalQualifier qualifiers[]) {
    V(vr), V(nvr), V(intervals), V(qualifiers);
    return not_provided(instance, "fmi3GetIntervalDecimal");
}

fmi3Status fmi3GetIntervalFraction(fmi3Instance instance, const fmi3ValueReference vr[],
                                   size_t nvr, fmi3UInt64 counters[], fmi3UInt64 resolutions[],
                                   fmi3IntervalQualifier qualifiers[]) {
    V(vr), V(nvr), V(counters), V(resolutions), V(qualifiers);
    return not_provided(instance, "fmi3GetIntervalFraction");
}

fmi3Status fmi3GetShiftDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                               fmi3Float64 shifts[]) {
    V(vr), V(nvr), V(shifts);
    return not_provided(instance, "fmi3GetShiftDecimal");
}

fmi3Status fmi3GetShiftFraction(fmi3Instance instance, const fmi3ValueReference vr[],
                                size_t nvr, fmi3UInt64 counters[], fmi3UInt64 resolutions[]) {
    V(vr), V(nvr), V(counters), V(resolutions);
    return not_provided(instance, "fmi3GetShiftFraction");
}

fmi3Status fmi3SetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference vr[],
                                  size_t nvr, const fmi3Float64 intervals[]) {
    V(vr), V(nvr), V(intervals);
    return not_provided(instance, "fmi3SetIntervalDecimal");
}

fmi3Status fmi3SetIntervalFraction(fmi3Instance instance, const fmi3ValueReference vr[],
                                   size_t nvr, const fmi3UInt64 counters[],
                                   const fmi3UInt64 resolutions[]) {
    V(vr), V(nvr), V(counters), V(resolutions);
    return not_provided(instance, "fmi3SetIntervalFraction");
}

fmi3Status fmi3SetShiftDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                               const fmi3Float64 shifts[]) {
    V(vr), V(nvr), V(shifts);
    return not_provided(instance, "fmi3SetShiftDecimal");
}

fmi3Status fmi3SetShiftFraction(fmi3Instance instance, const fmi3ValueReference vr[],
                                size_t nvr, const fmi3UInt64 counters[],
                                const fmi3UInt64 resolutions[]) {
    V(vr), V(nvr), V(counters), V(resolutions);
    return not_provided(instance, "fmi3SetShiftFraction");
}

fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance instance) {
    return not_provided(instance, "fmi3EvaluateDiscreteStates");
}

fmi3Status fmi3UpdateDiscreteStates(fmi3Instance instance, fmi3Boolean *discreteStatesNeedUpdate,
                                    fmi3Boolean *terminateSimulation,
                                    fmi3Boolean *nominalsOfContinuousStatesChanged,
                                    fmi3Boolean *valuesOfContinuousStatesChanged,
                                    fmi3Boolean *nextEventTimeDefined,
                                    fmi3Float64 *nextEventTime) {
    V(discreteStatesNeedUpdate), V(terminateSimulation), V(nominalsOfContinuousStatesChanged);
    V(valuesOfContinuousStatesChanged), V(nextEventTimeDefined), V(nextEventTime);
    return not_provided(instance, "fmi3UpdateDiscreteStates");
}

fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance instance) {
    return not_provided(instance, "fmi3EnterContinuousTimeMode");
}

fmi3Status fmi3CompletedIntegratorStep(fmi3Instance instance,
                                       fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi3Boolean *enterEventMode,
                                       fmi3Boolean *terminateSimulation) {
    V(noSetFMUStatePriorToCurrentPoint), V(enterEventMode), V(terminateSimulation);
    return not_provided(instance, "fmi3CompletedIntegratorStep");
}

fmi3Status fmi3SetTime(fmi3Instance instance, fmi3Float64 time) {
    V(time);
    return not_provided(instance, "fmi3SetTime");
}

fmi3Status fmi3SetContinuousStates(fmi3Instance instance, const fmi3Float64 continuousStates[],
                                   size_t nContinuousStates) {
    V(continuousStates), V(nContinuousStates);
    return not_provided(instance, "fmi3SetContinuousStates");
}

fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance instance, fmi3Float64 derivatives[],
                                             size_t nContinuousStates) {
    V(derivatives), V(nContinuousStates);
    return not_provided(instance, "fmi3GetContinuousStateDerivatives");
}

fmi3Status fmi3GetEventIndicators(fmi3Instance instance, fmi3Float64 eventIndicators[],
                                  size_t nEventIndicators) {
    V(eventIndicators), V(nEventIndicators);
    return not_provided(instance, "fmi3GetEventIndicators");
}

fmi3Status fmi3GetContinuousStates(fmi3Instance instance, fmi3Float64 continuousStates[],
                                   size_t nContinuousStates) {
    V(continuousStates), V(nContinuousStates);
    return not_provided(instance, "fmi3GetContinuousStates");
}

fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance instance, fmi3Float64 nominals[],
                                             size_t nContinuousStates) {
    V(nominals), V(nContinuousStates);
    return not_provided(instance, "fmi3GetNominalsOfContinuousStates");
}

fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance instance, size_t *nEventIndicators) {
    V(nEventIndicators);
    return not_provided(instance, "fmi3GetNumberOfEventIndicators");
}

fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance instance, size_t *nContinuousStates) {
    V(nContinuousStates);
    return not_provided(instance, "fmi3GetNumberOfContinuousStates");
}

fmi3Status fmi3ActivateModelPartition(fmi3Instance instance, fmi3ValueReference clockReference,
                                      fmi3Float64 activationTime) {
    V(clockReference), V(activationTime);
    return not_provided(instance, "fmi3ActivateModelPartition");
}

#endif
