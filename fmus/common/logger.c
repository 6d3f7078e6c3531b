#include "logger.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>

const char *const log_category_names[4] = {"logStatusError", "logStatusWarning", "logEvents", "logCalls"};

/* Hand one message to the master's callback: the one place where the two versions' loggers differ. */
#if FMI_VERSION == 2
static void deliver(const Logger *log, FmiStatus status, const char *category, const char *text) {
    /* The FMI 2.0 callback treats its message as a printf format: double every '%'. */
    char escaped[2048];
    size_t i, j = 0;
    for (i = 0; text[i] && j + 2 < sizeof escaped; i++) {
        escaped[j++] = text[i];
        if (text[i] == '%') escaped[j++] = '%';
    }
    escaped[j] = '\0';
    log->callback(log->environment, log->instance_name ? log->instance_name : "", status, category, escaped);
}
#else
static void deliver(const Logger *log, FmiStatus status, const char *category, const char *text) {
    /* FMI 3.0's message is plain text, and the callback takes no instance name. */
    log->callback(log->environment, status, category, text);
}
#endif

static void send(const Logger *log, FmiStatus status, unsigned category, const char *format, va_list args) {
    char text[1024];
    int bit = 0;

    vsnprintf(text, sizeof text, format, args);
    if (category == LOG_CATEGORY_ERROR && log->last_error && log->last_error_size > 0) {
        strncpy(log->last_error, text, log->last_error_size - 1);
        log->last_error[log->last_error_size - 1] = '\0';
    }
    if (!log->callback || (category != LOG_CATEGORY_ERROR && !(log->categories & category))) return;
    while (!(category & (1u << bit))) bit++;
    deliver(log, status, log_category_names[bit], text);
}

#define DEFINE_LOG_FUNCTION(function, status, category)         \
    void function(const Logger *log, const char *format, ...) { \
        va_list args;                                           \
        if (!log) return;                                       \
        va_start(args, format);                                 \
        send(log, status, category, format, args);              \
        va_end(args);                                           \
    }

DEFINE_LOG_FUNCTION(log_error, FMI_ERROR, LOG_CATEGORY_ERROR)
DEFINE_LOG_FUNCTION(log_warning, FMI_WARNING, LOG_CATEGORY_WARNING)
DEFINE_LOG_FUNCTION(log_event, FMI_OK, LOG_CATEGORY_EVENTS)
DEFINE_LOG_FUNCTION(log_call, FMI_OK, LOG_CATEGORY_CALLS)
