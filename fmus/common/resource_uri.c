#include "resource_uri.h"

#include <string.h>

static int hex_value(char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
}

int resource_uri_to_path(const char *uri, char *path, size_t size, const Logger *log) {
    const char *p;
    size_t n = 0;

    if (!uri) {
        log_error(log, FMI_NAME_INSTANTIATE ": fmuResourceLocation is NULL; this unit needs its resources/ folder");
        return -1;
    }
    if (strncmp(uri, "file:", 5) != 0) {
        log_error(log, FMI_NAME_INSTANTIATE ": fmuResourceLocation '%s' is not a file: URI", uri);
        return -1;
    }
    p = uri + 5;
    if (strncmp(p, "//localhost/", 12) == 0) p += 11;
    /* file:/p, file:///p and file:////p all name the absolute path /p. */
    while (p[0] == '/' && p[1] == '/') p++;
    if (p[0] != '/') {
        log_error(log, FMI_NAME_INSTANTIATE ": fmuResourceLocation '%s' does not name an absolute path", uri);
        return -1;
    }
    for (; *p; p++) {
        char c = *p;
        if (c == '%') {
            int hi = hex_value(p[1]), lo = hi < 0 ? -1 : hex_value(p[2]);
            if (hi < 0 || lo < 0) {
                log_error(log, FMI_NAME_INSTANTIATE ": fmuResourceLocation '%s' has a malformed percent escape", uri);
                return -1;
            }
            c = (char)(hi * 16 + lo);
            p += 2;
        }
        if (n + 1 >= size) {
            log_error(log, FMI_NAME_INSTANTIATE ": fmuResourceLocation '%s' is too long", uri);
            return -1;
        }
        path[n++] = c;
    }
    while (n > 1 && path[n - 1] == '/') n--;
    path[n] = '\0';
    return 0;
}
