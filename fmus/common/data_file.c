#include "data_file.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct {
    char name[64];
    size_t count, offset; /* values: into `values`; text: the byte offset of the first word in `words` */
    int text;
} Record;

struct DataFile {
    char path[4096], identifier[64], guid[128];
    Record *records;
    size_t n_records;
    double *values;
    char *words; /* the text records' words, each NUL-terminated, one after another */
    size_t words_size, words_capacity;
};

static char *read_text(const char *path, const Logger *log) {
    FILE *f = fopen(path, "rb");
    long size;
    char *text;
    if (!f) {
        log_error(log, "cannot open data file '%s': %s", path, strerror(errno));
        return NULL;
    }
    fseek(f, 0, SEEK_END);
    size = ftell(f);
    fseek(f, 0, SEEK_SET);
    text = (char *)malloc((size_t)size + 1);
    if (!text || fread(text, 1, (size_t)size, f) != (size_t)size) {
        log_error(log, "cannot read data file '%s'", path);
        free(text);
        fclose(f);
        return NULL;
    }
    text[size] = '\0';
    fclose(f);
    return text;
}

/* Next whitespace-separated token, skipping '#' comments to the end of the line. */
static char *next_token(char **cursor) {
    char *p = *cursor, *start;
    for (;;) {
        while (*p == ' ' || *p == '\t' || *p == '\r' || *p == '\n') p++;
        if (*p != '#') break;
        while (*p && *p != '\n') p++;
    }
    if (!*p) {
        *cursor = p;
        return NULL;
    }
    start = p;
    while (*p && *p != ' ' && *p != '\t' && *p != '\r' && *p != '\n') p++;
    if (*p) *p++ = '\0';
    *cursor = p;
    return start;
}

static int parse_header(DataFile *file, char **cursor, const Logger *log) {
    char *magic = next_token(cursor), *version = next_token(cursor);
    char *identifier = next_token(cursor), *guid = next_token(cursor);
    if (!magic || strcmp(magic, "aeroarma-data") != 0 || !version || strcmp(version, "1") != 0 || !identifier ||
        !guid) {
        log_error(log, "data file '%s': the first line must be 'aeroarma-data 1 <identifier> <guid>'", file->path);
        return -1;
    }
    snprintf(file->identifier, sizeof file->identifier, "%s", identifier);
    snprintf(file->guid, sizeof file->guid, "%s", guid);
    return 0;
}

/* The `r->count` words of a text record, appended to file->words. */
static int read_words(DataFile *file, Record *r, char **cursor, const Logger *log) {
    size_t i;
    r->offset = file->words_size;
    for (i = 0; i < r->count; i++) {
        char *word = next_token(cursor);
        size_t length;
        if (!word) {
            log_error(log, "data file '%s' is truncated: text record '%s' has %zu of its %zu words", file->path,
                      r->name, i, r->count);
            return -1;
        }
        length = strlen(word) + 1;
        while (file->words_size + length > file->words_capacity) {
            size_t capacity = file->words_capacity ? 2 * file->words_capacity : 256;
            char *grown = (char *)realloc(file->words, capacity);
            if (!grown) {
                log_error(log, "data file '%s': out of memory reading text record '%s'", file->path, r->name);
                return -1;
            }
            file->words = grown;
            file->words_capacity = capacity;
        }
        memcpy(file->words + file->words_size, word, length);
        file->words_size += length;
    }
    return 0;
}

DataFile *data_file_read(const char *path, const Logger *log) {
    DataFile *file = (DataFile *)calloc(1, sizeof *file);
    char *text, *cursor, *token, *end;
    size_t capacity_records = 16, capacity_values = 256, n_values = 0, i;

    if (!file) return NULL;
    snprintf(file->path, sizeof file->path, "%s", path);
    if (!(text = read_text(path, log))) {
        free(file);
        return NULL;
    }
    cursor = text;
    file->records = (Record *)malloc(capacity_records * sizeof(Record));
    file->values = (double *)malloc(capacity_values * sizeof(double));
    if (!file->records || !file->values || parse_header(file, &cursor, log) != 0) goto fail;

    while ((token = next_token(&cursor)) != NULL) {
        Record *r;
        char *count_token = next_token(&cursor);
        long count;
        int is_text = count_token && strcmp(count_token, "text") == 0;
        if (is_text) count_token = next_token(&cursor);
        if (strlen(token) >= sizeof r->name) {
            log_error(log, "data file '%s': record name '%.40s...' is too long", path, token);
            goto fail;
        }
        for (i = 0; i < file->n_records; i++)
            if (strcmp(file->records[i].name, token) == 0) {
                log_error(log, "data file '%s': record '%s' appears twice", path, token);
                goto fail;
            }
        count = count_token ? strtol(count_token, &end, 10) : -1;
        if (!count_token || *end != '\0' || count < 0) {
            log_error(log, "data file '%s': record '%s' needs a non-negative value count, found '%s'", path, token,
                      count_token ? count_token : "end of file");
            goto fail;
        }
        if (file->n_records == capacity_records) {
            Record *grown = (Record *)realloc(file->records, 2 * capacity_records * sizeof(Record));
            if (!grown) goto fail;
            file->records = grown;
            capacity_records *= 2;
        }
        r = &file->records[file->n_records++];
        snprintf(r->name, sizeof r->name, "%s", token);
        r->count = (size_t)count;
        r->text = is_text;
        if (is_text) {
            if (read_words(file, r, &cursor, log) != 0) goto fail;
            continue;
        }
        r->offset = n_values;
        for (i = 0; i < r->count; i++) {
            char *number = next_token(&cursor);
            double value;
            if (!number) {
                log_error(log, "data file '%s' is truncated: record '%s' has %zu of its %zu values", path, r->name,
                          i, r->count);
                goto fail;
            }
            errno = 0;
            value = strtod(number, &end);
            if (*end != '\0' || end == number || !isfinite(value)) {
                log_error(log, "data file '%s': record '%s' value %zu is '%s', not a finite number", path, r->name,
                          i + 1, number);
                goto fail;
            }
            if (n_values == capacity_values) {
                double *grown = (double *)realloc(file->values, 2 * capacity_values * sizeof(double));
                if (!grown) goto fail;
                file->values = grown;
                capacity_values *= 2;
            }
            file->values[n_values++] = value;
        }
    }
    free(text);
    return file;
fail:
    free(text);
    data_file_free(file);
    return NULL;
}

void data_file_free(DataFile *file) {
    if (!file) return;
    free(file->records);
    free(file->values);
    free(file->words);
    free(file);
}

const char *data_file_path(const DataFile *file) { return file->path; }
const char *data_file_identifier(const DataFile *file) { return file->identifier; }
const char *data_file_guid(const DataFile *file) { return file->guid; }

static const Record *find(const DataFile *file, const char *name) {
    size_t i;
    for (i = 0; i < file->n_records; i++)
        if (strcmp(file->records[i].name, name) == 0) return &file->records[i];
    return NULL;
}

/* Record `name` of the kind wanted (numbers or text), or NULL (logged). */
static const Record *find_kind(const DataFile *file, const char *name, int text, const Logger *log) {
    const Record *r = find(file, name);
    if (!r) {
        log_error(log, "data file '%s': record '%s' is missing", file->path, name);
        return NULL;
    }
    if (r->text != text) {
        log_error(log, "data file '%s': record '%s' holds %s, not %s", file->path, name, r->text ? "text" : "numbers",
                  text ? "text" : "numbers");
        return NULL;
    }
    return r;
}

int data_file_has(const DataFile *file, const char *name) { return find(file, name) != NULL; }

long data_file_count(const DataFile *file, const char *name, const Logger *log) {
    const Record *r = find_kind(file, name, 0, log);
    return r ? (long)r->count : -1;
}

int data_file_reals(const DataFile *file, const char *name, size_t count, double *out, const Logger *log) {
    const Record *r = find_kind(file, name, 0, log);
    if (!r) return -1;
    if (r->count != count) {
        log_error(log, "data file '%s': record '%s' has %zu values, expected %zu", file->path, name, r->count, count);
        return -1;
    }
    if (count) memcpy(out, file->values + r->offset, count * sizeof(double));
    return 0;
}

int data_file_integer(const DataFile *file, const char *name, long min, long max, long *out, const Logger *log) {
    double value;
    if (data_file_reals(file, name, 1, &value, log) != 0) return -1;
    if (value != floor(value) || value < (double)min || value > (double)max) {
        log_error(log, "data file '%s': record '%s' is %.17g, expected an integer in [%ld, %ld]", file->path, name,
                  value, min, max);
        return -1;
    }
    *out = (long)value;
    return 0;
}

long data_file_word_count(const DataFile *file, const char *name, const Logger *log) {
    const Record *r = find_kind(file, name, 1, log);
    return r ? (long)r->count : -1;
}

const char *data_file_word(const DataFile *file, const char *name, size_t index, const Logger *log) {
    const Record *r = find_kind(file, name, 1, log);
    const char *word;
    size_t i;
    if (!r) return NULL;
    if (index >= r->count) {
        log_error(log, "data file '%s': text record '%s' has %zu words, not %zu", file->path, name, r->count,
                  index + 1);
        return NULL;
    }
    word = file->words + r->offset;
    for (i = 0; i < index; i++) word += strlen(word) + 1;
    return word;
}
