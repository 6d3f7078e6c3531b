/* data_file.h: a unit's data in resources/<identifier>.dat, a small text format written by the
 * master (aeroarma.fmu_build):
 *
 *     aeroarma-data 1 <identifier> <guid>
 *     # comments
 *     <name> <count>
 *     <count numbers, any whitespace>
 *     <name> text <count>
 *     <count words: tokens without whitespace, not starting with '#'>
 *     ...
 *
 * Numbers are written with 17 significant digits, so they round-trip exactly. Every problem (missing
 * file, bad header, truncated record, a token that is not a number, a missing or mis-sized record) is
 * logged with the file and the record named.
 */
#ifndef AEROARMA_DATA_FILE_H
#define AEROARMA_DATA_FILE_H

#include <stddef.h>
#include "logger.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct DataFile DataFile;

/* Read and parse the whole file; NULL (logged) on any error. */
DataFile *data_file_read(const char *path, const Logger *log);
void data_file_free(DataFile *file);

const char *data_file_path(const DataFile *file);
const char *data_file_identifier(const DataFile *file);
const char *data_file_guid(const DataFile *file);

/* 1 if record `name` is there (numbers or text), 0 if not: for a record a later version added, whose
   absence means its old behaviour. Nothing is logged. */
int data_file_has(const DataFile *file, const char *name);
/* Number of values of record `name`, or -1 (logged as an error) if it is missing. */
long data_file_count(const DataFile *file, const char *name, const Logger *log);
/* Copy exactly `count` values of record `name` into `out`; -1 (logged) if missing or of another size. */
int data_file_reals(const DataFile *file, const char *name, size_t count, double *out, const Logger *log);
/* A record of one value that must be an integer in [min, max]; -1 (logged) otherwise. */
int data_file_integer(const DataFile *file, const char *name, long min, long max, long *out, const Logger *log);

/* Number of words of text record `name`, or -1 (logged) if it is missing or holds numbers (the number
   functions above likewise refuse a text record). */
long data_file_word_count(const DataFile *file, const char *name, const Logger *log);
/* Word `index` (0-based) of text record `name` (valid while the file is), or NULL (logged). */
const char *data_file_word(const DataFile *file, const char *name, size_t index, const Logger *log);

#ifdef __cplusplus
}
#endif
#endif
