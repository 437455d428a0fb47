/* The example's PD controller in C: the same arithmetic as the Rust `PdController`, on the
 * bus's C ABI (bus/include/lockstep.h). It loads the application's library named in
 * LOCKSTEP_CDYLIB (set by the launcher), so it links to nothing but libdl:
 *
 *   cc -std=c11 -O2 -I ../../bus/include -I generated -o c/controller c/controller.c -ldl
 */
#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>

#include "lockstep.h"
#include "spring_mass.h"

typedef int32_t (*serve_fn)(const ls_participant *, char *, size_t);
typedef int32_t (*param_fn)(const char *, double *);
typedef void (*fail_fn)(const char *);

typedef struct pd {
    double kp, kd, target, max_force;
} pd;

static int32_t step(void *user, uint64_t k, const void *const *inputs, void *output) {
    (void)k;
    const pd *c = user;
    const MassState *s = inputs[0];
    Force *out = output;
    double u = c->kp * (c->target - s->pos_m) - c->kd * s->vel_mps;
    /* clamp(u, -max, max), as Rust's f64::clamp for finite values */
    if (u < -c->max_force) u = -c->max_force;
    if (u > c->max_force) u = c->max_force;
    out->force_n = u;
    return 0;
}

static int32_t restore(void *user, const void *last) {
    (void)user;
    (void)last; /* stateless: the last output is all there is */
    return 0;
}

int main(void) {
    const char *path = getenv("LOCKSTEP_CDYLIB");
    if (!path) {
        fprintf(stderr, "controller: LOCKSTEP_CDYLIB is not set (start me through the launcher)\n");
        return LS_SETUP;
    }
    void *lib = dlopen(path, RTLD_NOW);
    if (!lib) {
        fprintf(stderr, "controller: %s\n", dlerror());
        return LS_SETUP;
    }
    serve_fn serve = (serve_fn)dlsym(lib, "ls_serve");
    param_fn param = (param_fn)dlsym(lib, "ls_param_f64");
    if (!serve || !param) {
        fprintf(stderr, "controller: %s lacks the lockstep C ABI\n", path);
        return LS_SETUP;
    }
    pd c;
    const char *keys[4] = {"kp", "kd", "target_m", "max_force_n"};
    double *values[4] = {&c.kp, &c.kd, &c.target, &c.max_force};
    for (int i = 0; i < 4; i++) {
        if (param(keys[i], values[i]) != 0) {
            fprintf(stderr, "controller: parameter `%s` is missing or not a number\n", keys[i]);
            return LS_SETUP;
        }
    }
    const char *input_types[1] = {SPRING_MASS_MASSSTATE_TYPE_NAME};
    const size_t input_sizes[1] = {sizeof(MassState)};
    ls_participant p = {
        .abi_version = LS_ABI_VERSION,
        .output_type = SPRING_MASS_FORCE_TYPE_NAME,
        .output_size = sizeof(Force),
        .n_inputs = 1,
        .input_types = input_types,
        .input_sizes = input_sizes,
        .init = NULL,
        .step = step,
        .restore = restore,
        .user = &c,
    };
    char err[1024] = {0};
    int32_t code = serve(&p, err, sizeof err);
    if (code == LS_SETUP) fprintf(stderr, "controller: %s\n", err);
    return code;
}
