// The text-side plug-ins of generate (docs/PLUGINS.md): `--image-cmd` makes the garment picture
// from the prompt, `--caption-cmd` describes the picture for the painter. Both run the user's
// program through gg/core/process.h (argv without a shell, placeholders, time-out).
#pragma once

#include <filesystem>
#include <string>

namespace gg {

// Runs `command` with {prompt} and {out} (= scratch/"generated.png") and returns the path of the
// image it wrote. Throws InvalidInputError "--image-cmd: ..." when the program fails, times out,
// or writes no decodable image.
std::filesystem::path run_image_command(const std::string& command, const std::string& prompt,
                                        const std::filesystem::path& scratch, double timeout_s);

// Runs `command` with {image} and {out} (= scratch/"caption.txt") and returns the caption: the
// file's text with runs of white space (newlines included) collapsed to one space and trimmed.
// Throws InvalidInputError "--caption-cmd: ..." when the program fails, times out, writes no file,
// an empty caption, or one over 2000 characters.
std::string run_caption_command(const std::string& command, const std::filesystem::path& image,
                                const std::filesystem::path& scratch, double timeout_s);

}  // namespace gg
