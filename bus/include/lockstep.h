/* lockstep: the C ABI of the participant loop. The text of lockstep::ffi::C_HEADER (a test keeps this file equal to it); do not edit. */
#ifndef LOCKSTEP_H
#define LOCKSTEP_H

#include <stddef.h>
#include <stdint.h>

#define LS_ABI_VERSION 1

/* Return values of ls_serve (exit with them). */
#define LS_STOPPED 0 /* the run completed */
#define LS_SETUP 1   /* could not start: err says why */
#define LS_FAULTED 2 /* this participant faulted; the scheduler was told */
#define LS_ABORTED 3 /* the run was aborted elsewhere */

/* Callbacks return 0, or call ls_fail(message) and return non-zero. Samples are the
 * #[repr(C)] structs of the application's generated header; their first field is the
 * step stamp, which the bus sets before the callback: leave it as it is. */
typedef int32_t (*ls_init_fn)(void *user, void *output);
typedef int32_t (*ls_step_fn)(void *user, uint64_t step, const void *const *inputs, void *output);
typedef int32_t (*ls_restore_fn)(void *user, const void *last_output);

typedef struct ls_participant {
    uint32_t abi_version;          /* LS_ABI_VERSION */
    const char *output_type;       /* type name of the output, e.g. DEMO_CONTROL_TYPE_NAME */
    size_t output_size;            /* sizeof the output struct */
    size_t n_inputs;               /* inputs, in the service's order */
    const char *const *input_types;
    const size_t *input_sizes;
    ls_init_fn init;               /* initial output of a plant; may be NULL */
    ls_step_fn step;               /* step k: inputs stamped k -> output */
    ls_restore_fn restore;         /* take over the state of the last published output */
    void *user;                    /* passed back to every callback */
} ls_participant;

/* Serves this process's role of the run (the launcher set LOCKSTEP_ARGS) until it ends. */
int32_t ls_serve(const ls_participant *participant, char *err, size_t err_len);
/* {"role", "service", "epoch", "takeover", "dt_s", "n_steps", "params"} or {"error"}, JSON. */
const char *ls_context_json(void);
/* The role's parameter `key` as a number: 0 (and *value set), 1 no such parameter, 2 not a number. */
int32_t ls_param_f64(const char *key, double *value);
/* The message of the fault a callback is about to return non-zero for. */
void ls_fail(const char *message);

#endif /* LOCKSTEP_H */
