#include "gg/body/npz.h"

#include <zip.h>

#include <algorithm>
#include <cstring>
#include <limits>

#include <fmt/core.h>

#include "gg/core/errors.h"

namespace gg::body {

size_t NpyArray::size() const {
  size_t n = 1;
  for (size_t d : shape) n *= d;
  return n;
}

namespace {

// Value of `key` in the header dict text ("'descr': '<f4', ..."), up to its end.
std::string header_value(const std::string& h, const std::string& key, const std::string& source) {
  const std::string k1 = "'" + key + "'", k2 = "\"" + key + "\"";
  size_t p = h.find(k1);
  size_t klen = k1.size();
  if (p == std::string::npos) {
    p = h.find(k2);
    klen = k2.size();
  }
  if (p == std::string::npos) throw InvalidInputError(fmt::format("{}: .npy header has no '{}'", source, key));
  p = h.find(':', p + klen);
  if (p == std::string::npos) throw InvalidInputError(fmt::format("{}: malformed .npy header", source));
  ++p;
  while (p < h.size() && h[p] == ' ') ++p;
  if (p >= h.size()) throw InvalidInputError(fmt::format("{}: malformed .npy header", source));
  size_t e;
  if (h[p] == '(') {
    e = h.find(')', p);
    if (e == std::string::npos) throw InvalidInputError(fmt::format("{}: malformed .npy shape", source));
    return h.substr(p, e - p + 1);
  }
  if (h[p] == '\'' || h[p] == '"') {
    e = h.find(h[p], p + 1);
    if (e == std::string::npos) throw InvalidInputError(fmt::format("{}: malformed .npy header", source));
    return h.substr(p + 1, e - p - 1);
  }
  e = h.find_first_of(",}", p);
  if (e == std::string::npos) throw InvalidInputError(fmt::format("{}: malformed .npy header", source));
  std::string v = h.substr(p, e - p);
  while (!v.empty() && v.back() == ' ') v.pop_back();
  return v;
}

template <class T>
double load_le(const std::uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));  // the host is little-endian (x86-64, aarch64)
  return static_cast<double>(v);
}

}  // namespace

NpyArray parse_npy(const std::uint8_t* b, size_t n, const std::string& source) {
  static const std::uint8_t magic[6] = {0x93, 'N', 'U', 'M', 'P', 'Y'};
  if (n < 10 || std::memcmp(b, magic, 6) != 0) {
    throw InvalidInputError(fmt::format("{}: not a .npy array (bad magic)", source));
  }
  const int major = b[6];
  size_t hlen = 0, off = 0;
  if (major == 1) {
    hlen = b[8] | (size_t(b[9]) << 8);
    off = 10;
  } else if (major == 2 || major == 3) {
    if (n < 12) throw InvalidInputError(fmt::format("{}: truncated .npy header", source));
    hlen = b[8] | (size_t(b[9]) << 8) | (size_t(b[10]) << 16) | (size_t(b[11]) << 24);
    off = 12;
  } else {
    throw InvalidInputError(fmt::format("{}: unsupported .npy version {}", source, major));
  }
  if (hlen > n - off) throw InvalidInputError(fmt::format("{}: truncated .npy header", source));
  const std::string h(reinterpret_cast<const char*>(b + off), hlen);
  NpyArray a;
  a.dtype = header_value(h, "descr", source);
  const std::string fortran = header_value(h, "fortran_order", source);
  if (fortran != "True" && fortran != "False") {
    throw InvalidInputError(fmt::format("{}: bad fortran_order '{}'", source, fortran));
  }
  const std::string shape = header_value(h, "shape", source);
  // "(3, 4)", "(5,)", "()"
  size_t p = 1;
  while (p < shape.size()) {
    while (p < shape.size() && (shape[p] == ' ' || shape[p] == ',')) ++p;
    if (p >= shape.size() || shape[p] == ')') break;
    size_t q = p;
    while (q < shape.size() && std::isdigit(static_cast<unsigned char>(shape[q]))) ++q;
    if (q == p || q - p > 18) throw InvalidInputError(fmt::format("{}: bad .npy shape {}", source, shape));
    a.shape.push_back(std::stoull(shape.substr(p, q - p)));
    p = q;
  }
  size_t item = 0;
  char kind = 0;
  if (a.dtype.size() == 3 && (a.dtype[0] == '<' || a.dtype[0] == '|' || a.dtype[0] == '=')) {
    kind = a.dtype[1];
    item = static_cast<size_t>(a.dtype[2] - '0');
  }
  const bool ok = (kind == 'f' && (item == 4 || item == 8)) || (kind == 'i' && (item == 1 || item == 4 || item == 8)) ||
                  (kind == 'u' && (item == 1 || item == 4 || item == 8)) || (kind == 'b' && item == 1);
  if (!ok || (item > 1 && a.dtype[0] == '|')) {
    throw InvalidInputError(fmt::format("{}: unsupported dtype '{}' (expected <f4, <f8, <i4, <i8, <u4, <u8, u1, i1 or b1)",
                                        source, a.dtype));
  }
  size_t count = 1;
  for (size_t d : a.shape) {
    if (d != 0 && count > std::numeric_limits<size_t>::max() / 16 / d) {
      throw InvalidInputError(fmt::format("{}: .npy shape {} is too large", source, shape));
    }
    count *= d;
  }
  const size_t data_off = off + hlen;
  if (n - data_off != count * item) {
    throw InvalidInputError(fmt::format("{}: .npy shape {} of {} needs {} bytes of data, the file has {}",
                                        source, shape, a.dtype, count * item, n - data_off));
  }
  a.data.resize(count);
  const std::uint8_t* d = b + data_off;
  for (size_t i = 0; i < count; ++i) {
    const std::uint8_t* q = d + i * item;
    double v = 0;
    if (kind == 'f') v = item == 4 ? load_le<float>(q) : load_le<double>(q);
    else if (kind == 'i') v = item == 1 ? load_le<std::int8_t>(q) : item == 4 ? load_le<std::int32_t>(q) : load_le<std::int64_t>(q);
    else if (kind == 'u') v = item == 1 ? load_le<std::uint8_t>(q) : item == 4 ? load_le<std::uint32_t>(q) : load_le<std::uint64_t>(q);
    else v = q[0] != 0;
    a.data[i] = v;
  }
  if (fortran == "True" && a.shape.size() > 1) {
    // Column-major to row-major: element with index tuple (i0..ik) sits at sum i_j * prod(shape[<j]).
    std::vector<double> c(count);
    const size_t nd = a.shape.size();
    std::vector<size_t> idx(nd, 0);
    for (size_t lin = 0; lin < count; ++lin) {
      size_t fo = 0, stride = 1;
      for (size_t j = 0; j < nd; ++j) {
        fo += idx[j] * stride;
        stride *= a.shape[j];
      }
      c[lin] = a.data[fo];
      for (size_t j = nd; j-- > 0;) {  // advance the C-order index
        if (++idx[j] < a.shape[j]) break;
        idx[j] = 0;
      }
    }
    a.data.swap(c);
  }
  return a;
}

struct NpzFile::Zip {
  zip_t* z = nullptr;
  ~Zip() {
    if (z) zip_discard(z);
  }
};

NpzFile::NpzFile(const std::filesystem::path& path) : path_(path), zip_(std::make_unique<Zip>()) {
  int err = 0;
  zip_->z = zip_open(path.c_str(), ZIP_RDONLY | ZIP_CHECKCONS, &err);
  if (!zip_->z) {
    zip_error_t ze;
    zip_error_init_with_code(&ze, err);
    const std::string msg = zip_error_strerror(&ze);
    zip_error_fini(&ze);
    if (err == ZIP_ER_OPEN || err == ZIP_ER_NOENT || err == ZIP_ER_READ) {
      throw IoError(fmt::format("{}: cannot open ({})", path.string(), msg));
    }
    throw InvalidInputError(fmt::format("{}: not a valid .npz (zip) file ({})", path.string(), msg));
  }
  const zip_int64_t n = zip_get_num_entries(zip_->z, 0);
  for (zip_int64_t i = 0; i < n; ++i) {
    const char* name = zip_get_name(zip_->z, static_cast<zip_uint64_t>(i), 0);
    if (!name) continue;
    std::string s = name;
    if (s.size() > 4 && s.substr(s.size() - 4) == ".npy") s.resize(s.size() - 4);
    names_.push_back(s);
  }
}

NpzFile::~NpzFile() = default;

bool NpzFile::contains(const std::string& name) const {
  return std::find(names_.begin(), names_.end(), name) != names_.end();
}

NpyArray NpzFile::read(const std::string& name) const {
  const std::string source = fmt::format("{}: {}", path_.string(), name);
  zip_int64_t idx = zip_name_locate(zip_->z, (name + ".npy").c_str(), 0);
  if (idx < 0) idx = zip_name_locate(zip_->z, name.c_str(), 0);
  if (idx < 0) throw InvalidInputError(fmt::format("{}: the archive has no array '{}'", path_.string(), name));
  zip_stat_t st;
  zip_stat_init(&st);
  if (zip_stat_index(zip_->z, static_cast<zip_uint64_t>(idx), 0, &st) != 0 || !(st.valid & ZIP_STAT_SIZE)) {
    throw InvalidInputError(fmt::format("{}: unreadable zip entry", source));
  }
  if (st.size > (zip_uint64_t(1) << 34)) throw InvalidInputError(fmt::format("{}: entry too large", source));
  std::vector<std::uint8_t> buf(static_cast<size_t>(st.size));
  zip_file_t* f = zip_fopen_index(zip_->z, static_cast<zip_uint64_t>(idx), 0);
  if (!f) throw InvalidInputError(fmt::format("{}: cannot read zip entry ({})", source, zip_strerror(zip_->z)));
  size_t got = 0;
  while (got < buf.size()) {
    const zip_int64_t r = zip_fread(f, buf.data() + got, buf.size() - got);
    if (r <= 0) break;
    got += static_cast<size_t>(r);
  }
  const bool failed = got != buf.size();
  const std::string ferr = zip_file_strerror(f);
  // zip_fclose reports a CRC mismatch of the entry.
  const int close_err = zip_fclose(f);
  if (failed || close_err != 0) {
    throw InvalidInputError(fmt::format("{}: corrupt zip entry ({})", source,
                                        failed ? ferr : std::string(zip_strerror(zip_->z))));
  }
  return parse_npy(buf.data(), buf.size(), source);
}

}  // namespace gg::body
