// `--mask-cmd`: a user's own segmenter (rembg, SAM, ...) run as an external program, following the
// plug-in protocol of every *-cmd option (argv template, no shell, placeholders, time-out).
#pragma once

#include <filesystem>
#include <string>

#include "gg/guide/segment.h"

namespace gg {

// Runs `command` (placeholders {image}: the input picture, {out}: the PNG the program must write)
// in a private temporary directory, reads {out} as read_mask does (alpha when it has one, else the
// first channel, > 127 inside, resized when only the resolution differs) and cleans it to its
// largest component with holes filled. method = "mask command <prog>", confidence 1.
// Throws InvalidInputError "--mask-cmd: ..." when the program fails, times out, writes nothing
// or a mask covering under 0.5% of the image.
SegmentResult run_mask_command(const std::string& command, const std::filesystem::path& image,
                               cv::Size image_size, double timeout_s);

}  // namespace gg
