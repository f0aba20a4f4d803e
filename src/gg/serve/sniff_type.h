// Upload type checks by content, never by file name: the leading bytes of an image (PNG, JPEG) or
// a mesh (OBJ text, PLY, binary glTF) decide what a part of a request is.
#pragma once

#include <string>
#include <string_view>

namespace gg::serve {

// "png", "jpeg", or "" when `data` is neither.
std::string sniff_image(std::string_view data);

// "obj", "ply", "glb", or "" when `data` is none of them. OBJ: valid UTF-8/ASCII text without NUL
// bytes whose first statement lines are OBJ keywords and that has at least one "v" line.
std::string sniff_mesh(std::string_view data);

}  // namespace gg::serve
