// NumPy .npy arrays and .npz archives (a zip of .npy files, stored or deflated as written by
// np.savez / np.savez_compressed). The zip container is read with libzip; the .npy header is parsed
// here and every size is checked against the bytes, so corrupt files fail with one clear message.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace gg::body {

// One array, converted to double, in C (row-major) order whatever the file's order was.
struct NpyArray {
  std::string dtype;           // the file's descr: "<f4", "<f8", "<i4", "<i8", "<u4", "|u1", ...
  std::vector<size_t> shape;   // empty for a scalar
  std::vector<double> data;    // prod(shape) values, row-major
  size_t size() const;         // prod(shape)
  double at(size_t i, size_t j) const { return data[i * shape[1] + j]; }
};

// Parses the bytes of one .npy file. `source` names it in errors ("model.npz: f.npy: ...").
// Supported dtypes: little-endian f4, f8, i4, i8, u4, u8 and one-byte u1, i1, b1; C or Fortran order.
// Throws InvalidInputError for a bad magic, header, dtype or a size that does not match the data.
NpyArray parse_npy(const std::uint8_t* bytes, size_t n, const std::string& source);

class NpzFile {
 public:
  // Opens the archive and reads its directory; throws IoError / InvalidInputError.
  explicit NpzFile(const std::filesystem::path& path);
  ~NpzFile();
  NpzFile(const NpzFile&) = delete;
  NpzFile& operator=(const NpzFile&) = delete;

  // Array names (entry names without ".npy").
  const std::vector<std::string>& names() const { return names_; }
  bool contains(const std::string& name) const;
  // Reads and parses one array; throws InvalidInputError when it is missing or corrupt.
  NpyArray read(const std::string& name) const;

 private:
  std::filesystem::path path_;
  struct Zip;
  std::unique_ptr<Zip> zip_;
  std::vector<std::string> names_;
};

}  // namespace gg::body
