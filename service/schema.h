#pragma once

#include <span>

#include "common/util/status.h"
#include "service/sqlite_connection.h"

namespace rayfarm::service {

// The store's schema and how a database gets there. The version lives in the file's header
// (PRAGMA user_version); the file says it is ours with PRAGMA application_id. Migration N
// takes a database of version N-1 to N; the list is ordered, only ever appended to, and a
// step once released is never edited (a database in the field has run it).
//
// Rules for a new step: add a Migration at the end; keep it runnable inside one transaction
// (no PRAGMA foreign_keys, no VACUUM); backfill what a new column means for old rows; add the
// test data of the previous version to schema_test.cpp.
struct Migration {
    int version;          // the version this step produces
    const char* summary;  // what it changes, for the log
    const char* sql;      // one or more statements
};

// 'rayf' as a big-endian integer: a file whose application_id is something else belongs to
// another program.
inline constexpr int kApplicationId = 0x72617966;

// Every step, in order; kSchemaVersion is the last one's version.
std::span<const Migration> Migrations();
int SchemaVersion();

// Runs the steps after the database's version up to `target` (all of them by default) in one
// transaction, with the version and application id, so a crash leaves the old version or the
// new one, never a mix. The caller has checked that the version is not newer than this
// build's. Returns the version the database had. Errors name the file and the failed step.
Expected<int> MigrateTo(SqliteConnection& connection, int target);

}  // namespace rayfarm::service
