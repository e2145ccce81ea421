// The ZIP plug-in: recordings' archives written and read with libzip, built as a module that the
// program loads only when a run is recorded or a recording is read. libzip brings OpenSSL's
// libcrypto, whose loading took 3 ms at every start of the program (docs/speed.md), and irace
// starts one program per evaluation. The functions report a problem as text instead of
// throwing, so the module needs nothing of the program.
#include <zip.h>

#include <algorithm>
#include <cstdio>
#include <ctime>
#include <string>
#include <utility>
#include <vector>

namespace {

// Every entry gets this modification time (1980-01-01, the ZIP format's epoch), so that the
// same run gives the same bytes.
constexpr time_t kEntryTime = 315532800;

std::string zip_problem(zip_error_t* error) {
  const std::string text = zip_error_strerror(error);
  zip_error_fini(error);
  return text;
}

}  // namespace

extern "C" {

// The bytes of a ZIP archive (deflate, level 9) holding `files` in this order; false with
// `error` set ("what: libzip's message") when libzip fails.
bool habanero_zip_write(const std::vector<std::pair<std::string, std::string>>* files,
                        std::vector<unsigned char>* out, std::string* error) {
  zip_error_t ze;
  zip_error_init(&ze);
  zip_source_t* buffer = zip_source_buffer_create(nullptr, 0, 0, &ze);
  if (buffer == nullptr) {
    *error = zip_problem(&ze);
    return false;
  }
  zip_t* archive = zip_open_from_source(buffer, ZIP_TRUNCATE, &ze);
  if (archive == nullptr) {
    zip_source_free(buffer);
    *error = zip_problem(&ze);
    return false;
  }
  zip_source_keep(buffer);  // read back after zip_close
  const auto fail = [&](const std::string& what) {
    *error = what + ": " + zip_strerror(archive);
    zip_discard(archive);
    zip_source_free(buffer);
    return false;
  };
  for (const auto& [name, data] : *files) {
    zip_source_t* source = zip_source_buffer(archive, data.data(), data.size(), 0);
    if (source == nullptr) return fail(name);
    const zip_int64_t index = zip_file_add(archive, name.c_str(), source, ZIP_FL_ENC_UTF_8);
    if (index < 0) {
      zip_source_free(source);
      return fail(name);
    }
    const auto i = static_cast<zip_uint64_t>(index);
    if (zip_set_file_compression(archive, i, ZIP_CM_DEFLATE, 9) < 0 ||
        zip_file_set_mtime(archive, i, kEntryTime, 0) < 0) {
      return fail(name);
    }
  }
  if (zip_close(archive) < 0) return fail("writing the archive");
  out->clear();
  if (zip_source_open(buffer) == 0) {
    zip_source_seek(buffer, 0, SEEK_END);
    const zip_int64_t size = zip_source_tell(buffer);
    zip_source_seek(buffer, 0, SEEK_SET);
    out->resize(static_cast<std::size_t>(std::max<zip_int64_t>(size, 0)));
    const zip_int64_t got = zip_source_read(buffer, out->data(), out->size());
    zip_source_close(buffer);
    if (got != size) out->clear();
  }
  zip_source_free(buffer);
  if (out->empty()) {
    *error = "cannot read back the archive written";
    return false;
  }
  return true;
}

// Reads the entries `names` of the archive at `path` into `out` (in that order; an absent
// entry whose `required` flag is false reads as ""). False with `error` saying what is wrong,
// worded after the path: "not a recording (...)", "NAME is N bytes, more than ...", ...
bool habanero_zip_read(const char* path, const std::vector<std::pair<std::string, bool>>* names,
                       unsigned long long max_bytes, std::vector<std::string>* out,
                       std::string* error) {
  int code = 0;
  zip_t* archive = zip_open(path, ZIP_RDONLY, &code);
  if (archive == nullptr) {
    zip_error_t ze;
    zip_error_init_with_code(&ze, code);
    *error = "not a recording (" + zip_problem(&ze) + ")";
    return false;
  }
  out->clear();
  for (const auto& [name, required] : *names) {
    zip_stat_t st;
    zip_stat_init(&st);
    if (zip_stat(archive, name.c_str(), 0, &st) < 0) {
      if (!required) {
        out->emplace_back();
        continue;
      }
      zip_close(archive);
      *error = "not a recording (no " + name + " in the archive)";
      return false;
    }
    if (st.size > max_bytes) {
      zip_close(archive);
      *error = name + " is " + std::to_string(st.size) + " bytes, more than a recording holds";
      return false;
    }
    zip_file_t* f = zip_fopen(archive, name.c_str(), 0);
    std::string data(static_cast<std::size_t>(st.size), '\0');
    const zip_int64_t got = f == nullptr ? -1 : zip_fread(f, data.data(), st.size);
    if (f != nullptr) zip_fclose(f);
    if (got < 0 || static_cast<zip_uint64_t>(got) != st.size) {
      zip_close(archive);
      *error = name + " is damaged in the archive";
      return false;
    }
    out->push_back(std::move(data));
  }
  zip_close(archive);
  return true;
}

}  // extern "C"
