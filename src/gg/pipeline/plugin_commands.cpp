#include "gg/pipeline/plugin_commands.h"

#include <cctype>
#include <system_error>

#include <fmt/core.h>

#include "gg/core/atomic_file.h"
#include "gg/core/errors.h"
#include "gg/core/log.h"
#include "gg/core/process.h"
#include "gg/io/image_io.h"

namespace gg {
namespace fs = std::filesystem;

fs::path run_image_command(const std::string& command, const std::string& prompt, const fs::path& scratch,
                           double timeout_s) {
  const fs::path out = scratch / "generated.png";
  std::error_code ec;
  fs::remove(out, ec);
  const auto argv = substitute_placeholders(split_command(command), {{"prompt", prompt}, {"out", out.string()}});
  info("generate: running image program '{}'", argv.front());
  run_process_checked(argv, timeout_s, "--image-cmd");
  if (!fs::exists(out)) {
    throw InvalidInputError(
        fmt::format("--image-cmd: '{}' exited with 0 without writing its image ({{out}})", argv.front()));
  }
  try {
    (void)read_image(out);
  } catch (const Error& e) {
    // Name the program, not the scratch file it wrote.
    std::string m = e.what();
    const std::string f = out.string() + ": ";
    if (m.rfind(f, 0) == 0) m = m.substr(f.size());
    throw InvalidInputError(fmt::format("--image-cmd: '{}' wrote an unreadable image: {}", argv.front(), m));
  }
  return out;
}

std::string run_caption_command(const std::string& command, const fs::path& image, const fs::path& scratch,
                                double timeout_s) {
  const fs::path out = scratch / "caption.txt";
  std::error_code ec;
  fs::remove(out, ec);
  const auto argv =
      substitute_placeholders(split_command(command), {{"image", image.string()}, {"out", out.string()}});
  info("generate: running caption program '{}'", argv.front());
  run_process_checked(argv, timeout_s, "--caption-cmd");
  if (!fs::exists(out)) {
    throw InvalidInputError(
        fmt::format("--caption-cmd: '{}' exited with 0 without writing its caption ({{out}})", argv.front()));
  }
  const std::string text = read_text_file(out);
  std::string caption;
  bool space = false;
  for (char c : text) {
    if (std::isspace(static_cast<unsigned char>(c))) {
      space = !caption.empty();
      continue;
    }
    if (static_cast<unsigned char>(c) < 0x20) continue;  // other control characters
    if (space) caption += ' ';
    space = false;
    caption += c;
  }
  if (caption.empty()) {
    throw InvalidInputError(fmt::format("--caption-cmd: '{}' wrote an empty caption", argv.front()));
  }
  if (caption.size() > 2000) {
    throw InvalidInputError(fmt::format("--caption-cmd: '{}' wrote a caption of {} characters (at most 2000)",
                                        argv.front(), caption.size()));
  }
  return caption;
}

}  // namespace gg
