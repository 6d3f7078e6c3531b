/* test_logger.c: the logger through the FMI-version seam, built once per version (FMI_VERSION 2 and 3):
 * the callback gets the status, category and text the version asks for, disabled categories are
 * dropped, errors are always sent and kept. */
#include <string.h>

#include "logger.h"
#include "check.h"

/* What the last callback received. */
static struct {
    int calls;
    FmiEnvironment environment;
    FmiStatus status;
    char instance[64], category[64], message[256];
} got;

static void keep(FmiEnvironment environment, FmiStatus status, const char *category, const char *message) {
    got.calls++;
    got.environment = environment;
    got.status = status;
    strncpy(got.category, category, sizeof got.category - 1);
    strncpy(got.message, message, sizeof got.message - 1);
}

/* The callback of the version under test, in the standard's signature (FmiLogger). */
#if FMI_VERSION == 2
static void callback(FmiEnvironment environment, const char *instance, FmiStatus status, const char *category,
                     const char *message, ...) {
    strncpy(got.instance, instance, sizeof got.instance - 1);
    keep(environment, status, category, message);
}
#else
static void callback(FmiEnvironment environment, FmiStatus status, const char *category, const char *message) {
    keep(environment, status, category, message);
}
#endif

int main(void) {
    int master = 0;
    char last_error[64] = "";
    Logger log;
    memset(&got, 0, sizeof got);
    memset(&log, 0, sizeof log);
    log.callback = callback;
    log.environment = &master;
    log.instance_name = "wing";
    log.categories = LOG_CATEGORY_EVENTS;
    log.last_error = last_error;
    log.last_error_size = sizeof last_error;

    log_event(&log, "load %d%%", 50);
    CHECK(got.calls == 1 && got.environment == &master, "an enabled event reaches the master's callback");
    CHECK(got.status == FMI_OK && strcmp(got.category, "logEvents") == 0, "event: status %d, category '%s'",
          (int)got.status, got.category);
#if FMI_VERSION == 2
    CHECK(strcmp(got.message, "load 50%%") == 0, "FMI 2.0's message is a format: '%%' doubled, got '%s'",
          got.message);
    CHECK(strcmp(got.instance, "wing") == 0, "FMI 2.0 passes the instance name, got '%s'", got.instance);
#else
    CHECK(strcmp(got.message, "load 50%") == 0, "FMI 3.0's message is plain text, got '%s'", got.message);
#endif

    log_call(&log, "fmiDoStep");
    CHECK(got.calls == 1, "a disabled category (logCalls) is dropped");

    log_error(&log, "bad %s", "value");
    CHECK(got.calls == 2 && got.status == FMI_ERROR && strcmp(got.category, "logStatusError") == 0,
          "errors are always sent, with the error status");
    CHECK(strcmp(last_error, "bad value") == 0, "the last error is kept: '%s'", last_error);

    log.callback = NULL;
    log_error(&log, "no master");
    CHECK(got.calls == 2 && strcmp(last_error, "no master") == 0, "no callback: dropped, still kept");
    return check_summary();
}
