/*
 * The FMI 2.0 logger callback of harness::importer.
 *
 * fmi2CallbackLogger is a C variadic function (printf-style), which stable
 * Rust cannot define. This shim formats the message with vsnprintf and hands
 * the finished text to the Rust sink whose pointer is the first field of the
 * component environment (struct harness_environment below, mirrored by
 * `Environment` in src/importer/logger.rs).
 */
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>

/* Receives one finished message; every string may be NULL. */
typedef void (*harness_log_sink)(void *environment, const char *instance_name, int status,
                                 const char *category, const char *message);

/* The start of the Rust `Environment` (#[repr(C)]): only `sink` is read here. */
struct harness_environment {
    harness_log_sink sink;
};

/* Messages that fit are formatted on the stack; longer ones are measured and heap-allocated. */
#define HARNESS_LOG_BUFFER 512

void harness_importer_logger(void *environment, const char *instance_name, int status,
                             const char *category, const char *message, ...) {
    struct harness_environment *env = (struct harness_environment *)environment;
    char buffer[HARNESS_LOG_BUFFER];
    va_list args;
    va_list again;
    int length;

    if (env == NULL || env->sink == NULL) {
        return;
    }
    if (message == NULL) {
        env->sink(environment, instance_name, status, category, NULL);
        return;
    }

    va_start(args, message);
    va_copy(again, args);
    /* Measures the full length and formats what fits. */
    length = vsnprintf(buffer, sizeof buffer, message, args);
    va_end(args);

    if (length < 0) {
        /* An invalid format: pass it on unformatted rather than lose the message. */
        env->sink(environment, instance_name, status, category, message);
    } else if ((size_t)length < sizeof buffer) {
        env->sink(environment, instance_name, status, category, buffer);
    } else {
        size_t size = (size_t)length + 1;
        char *text = (char *)malloc(size);
        if (text != NULL && vsnprintf(text, size, message, again) >= 0) {
            env->sink(environment, instance_name, status, category, text);
        } else {
            /* Out of memory: the truncated text is better than nothing. */
            env->sink(environment, instance_name, status, category, buffer);
        }
        free(text);
    }
    va_end(again);
}
