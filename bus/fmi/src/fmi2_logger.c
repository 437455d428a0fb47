/* The FMI 2.0 logger callback (fmi2CallbackLogger) for lockstep-fmi.
 *
 * fmi2CallbackLogger is variadic: `message` is a printf format string followed by its
 * arguments. Stable Rust cannot define a variadic function, so this shim formats the message
 * with vsnprintf and hands the result to the crate's sink, lockstep_fmi_log_sink, which has
 * the FMI 3.0 logger's (non-variadic) signature, fmi3LogMessageCallback. */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

void lockstep_fmi_log_sink(void *env, int status, const char *category, const char *message);

void lockstep_fmi2_logger(void *env, const char *instance_name, int status,
                          const char *category, const char *message, ...) {
    char small[512];
    char *buf = small;
    va_list args;
    int len;

    (void)instance_name;
    if (!message) {
        lockstep_fmi_log_sink(env, status, category, "");
        return;
    }
    va_start(args, message);
    len = vsnprintf(small, sizeof small, message, args);
    va_end(args);
    if (len < 0) {
        lockstep_fmi_log_sink(env, status, category, message);
        return;
    }
    if ((size_t)len >= sizeof small) {
        buf = (char *)malloc((size_t)len + 1);
        if (!buf) {
            lockstep_fmi_log_sink(env, status, category, small);
            return;
        }
        va_start(args, message);
        vsnprintf(buf, (size_t)len + 1, message, args);
        va_end(args);
    }
    lockstep_fmi_log_sink(env, status, category, buf);
    if (buf != small) {
        free(buf);
    }
}
