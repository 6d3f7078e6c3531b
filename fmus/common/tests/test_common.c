/* Unit tests of the generic layer's parsers: every resource-URI form masters send, and the data file's
   error paths (each must fail with a message naming the file and the record). */
#include <stdio.h>
#include <string.h>

#include "data_file.h"
#include "resource_uri.h"
#include "check.h"

static char last_error[1024];


static Logger quiet_logger(void) {
    Logger log;
    memset(&log, 0, sizeof log);
    log.last_error = last_error;
    log.last_error_size = sizeof last_error;
    return log;
}

static void test_uris(void) {
    const char *forms[] = {"file:/tmp/a%20b/resources", "file:///tmp/a%20b/resources", "file:////tmp/a%20b/resources",
                           "file:///tmp/a%20b/resources/", "file://localhost/tmp/a%20b/resources",
                           "file:/tmp/a b/resources/"};
    Logger log = quiet_logger();
    char path[256];
    size_t i;
    for (i = 0; i < sizeof forms / sizeof *forms; i++) {
        int rc = resource_uri_to_path(forms[i], path, sizeof path, &log);
        CHECK(rc == 0 && strcmp(path, "/tmp/a b/resources") == 0, "'%s' -> '%s' (rc %d)", forms[i], path, rc);
    }
    CHECK(resource_uri_to_path(NULL, path, sizeof path, &log) != 0 && strstr(last_error, "NULL"), "NULL uri");
    CHECK(resource_uri_to_path("http://x/y", path, sizeof path, &log) != 0 && strstr(last_error, "not a file"),
          "http uri: %s", last_error);
    CHECK(resource_uri_to_path("file:///a%2", path, sizeof path, &log) != 0 && strstr(last_error, "percent"),
          "bad escape: %s", last_error);
}

static const char *write_file(const char *dir, const char *name, const char *text) {
    static char path[1024];
    FILE *f;
    snprintf(path, sizeof path, "%s/%s", dir, name);
    f = fopen(path, "w");
    fputs(text, f);
    fclose(f);
    return path;
}

static void expect_error(const char *dir, const char *text, const char *fragment) {
    Logger log = quiet_logger();
    DataFile *file;
    last_error[0] = '\0';
    file = data_file_read(write_file(dir, "bad.dat", text), &log);
    CHECK(file == NULL && strstr(last_error, fragment) != NULL, "expected '%s', got '%s'", fragment, last_error);
    data_file_free(file);
}

static void test_data_file(const char *dir) {
    Logger log = quiet_logger();
    double m[4];
    long n;
    DataFile *file = data_file_read(
        write_file(dir, "good.dat", "aeroarma-data 1 structure {g}\n# comment\nN 1\n2\nM 4\n1 0.5\n-2e-3 4 # tail\n"),
        &log);
    CHECK(file != NULL, "good file: %s", last_error);
    if (!file) return;
    CHECK(strcmp(data_file_identifier(file), "structure") == 0 && strcmp(data_file_guid(file), "{g}") == 0, "header");
    CHECK(data_file_integer(file, "N", 1, 10, &n, &log) == 0 && n == 2, "N");
    CHECK(data_file_reals(file, "M", 4, m, &log) == 0 && m[2] == -2e-3 && m[3] == 4.0, "M values");
    CHECK(data_file_reals(file, "M", 3, m, &log) != 0 && strstr(last_error, "has 4 values, expected 3"), "%s",
          last_error);
    CHECK(data_file_reals(file, "K", 4, m, &log) != 0 && strstr(last_error, "'K' is missing"), "%s", last_error);
    CHECK(data_file_integer(file, "N", 3, 10, &n, &log) != 0 && strstr(last_error, "integer in [3, 10]"), "%s",
          last_error);
    data_file_free(file);

    expect_error(dir, "", "first line");
    expect_error(dir, "aeroarma-data 2 structure g\n", "first line");
    expect_error(dir, "aeroarma-data 1 structure g\nM 4\n1 2 3\n", "truncated: record 'M' has 3 of its 4");
    expect_error(dir, "aeroarma-data 1 structure g\nM 2\n1 x\n", "record 'M' value 2 is 'x'");
    expect_error(dir, "aeroarma-data 1 structure g\nM 1\nnan\n", "not a finite number");
    expect_error(dir, "aeroarma-data 1 structure g\nM 1\n1\nM 1\n2\n", "appears twice");
    expect_error(dir, "aeroarma-data 1 structure g\nM x\n", "non-negative value count");
    expect_error(dir, "aeroarma-data 1 structure g\nnames text 3\na.b c\n", "text record 'names' has 2 of its 3");
    expect_error(dir, "aeroarma-data 1 structure g\nnames text\n", "non-negative value count");
    {
        Logger l = quiet_logger();
        CHECK(data_file_read("/nonexistent/dir/x.dat", &l) == NULL && strstr(last_error, "cannot open"), "%s",
              last_error);
    }
}

/* Text records: words between number records, refused where numbers are asked for and vice versa. */
static void test_text_records(const char *dir) {
    Logger log = quiet_logger();
    double x[2];
    DataFile *file = data_file_read(write_file(dir, "text.dat", "aeroarma-data 1 aeroelastic {g}\nx 2\n1 2\n"
                                               "names text 3\ntip.deflection tip.twist\n# c\nroot\nempty text 0\n"
                                               "y 1\n7\n"),
                                    &log);
    const char *word;
    CHECK(file != NULL, "text file: %s", last_error);
    if (!file) return;
    CHECK(data_file_word_count(file, "names", &log) == 3 && data_file_word_count(file, "empty", &log) == 0, "counts");
    word = data_file_word(file, "names", 0, &log);
    CHECK(word && strcmp(word, "tip.deflection") == 0, "word 0: %s", word ? word : "NULL");
    word = data_file_word(file, "names", 2, &log);
    CHECK(word && strcmp(word, "root") == 0, "word 2 (after a comment): %s", word ? word : "NULL");
    CHECK(data_file_word(file, "names", 3, &log) == NULL && strstr(last_error, "has 3 words, not 4"), "%s", last_error);
    CHECK(data_file_reals(file, "y", 1, x, &log) == 0 && x[0] == 7.0, "a number record after text");
    CHECK(data_file_reals(file, "names", 3, x, &log) != 0 && strstr(last_error, "'names' holds text, not numbers"),
          "%s", last_error);
    CHECK(data_file_count(file, "names", &log) < 0, "count of a text record");
    last_error[0] = '\0';
    CHECK(data_file_has(file, "names") && data_file_has(file, "y") && !data_file_has(file, "missing") &&
              last_error[0] == '\0',
          "data_file_has: a text record, a number record, none (nothing logged)");
    CHECK(data_file_word_count(file, "x", &log) < 0 && strstr(last_error, "'x' holds numbers, not text"), "%s",
          last_error);
    CHECK(data_file_word(file, "missing", 0, &log) == NULL && strstr(last_error, "'missing' is missing"), "%s",
          last_error);
    data_file_free(file);
}

int main(int argc, char **argv) {
    test_uris();
    test_data_file(argc > 1 ? argv[1] : ".");
    test_text_records(argc > 1 ? argv[1] : ".");
    return check_summary();
}
