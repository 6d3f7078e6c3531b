/* logger.h: messages through the master's logger callback, with the standard status categories, in
 * the types of the FMI-version seam (fmi_version.h): the same calls log under FMI 2.0 or 3.0. */
#ifndef AEROARMA_LOGGER_H
#define AEROARMA_LOGGER_H

#include "fmi_version.h"

#ifdef __cplusplus
extern "C" {
#endif

enum {
    LOG_CATEGORY_ERROR = 1u << 0,   /* logStatusError: always sent */
    LOG_CATEGORY_WARNING = 1u << 1, /* logStatusWarning */
    LOG_CATEGORY_EVENTS = 1u << 2,  /* logEvents: initialization, re-discretization, progress */
    LOG_CATEGORY_CALLS = 1u << 3,   /* logCalls: every FMI call, for debugging a master */
    LOG_CATEGORY_ALL = (1u << 4) - 1
};

typedef struct {
    FmiLogger callback; /* may be NULL: messages are then dropped */
    FmiEnvironment environment;
    const char *instance_name; /* sent with each message under FMI 2.0 (FMI 3.0's callback has none) */
    unsigned categories; /* enabled by SetDebugLogging; errors are always sent */
    char *last_error;    /* optional buffer (size last_error_size) that keeps the last error text */
    size_t last_error_size;
} Logger;

/* Category names in the order of the bits above (as listed in modelDescription.xml). */
extern const char *const log_category_names[4];

void log_error(const Logger *log, const char *format, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;
void log_warning(const Logger *log, const char *format, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;
void log_event(const Logger *log, const char *format, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;
void log_call(const Logger *log, const char *format, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

#ifdef __cplusplus
}
#endif
#endif
