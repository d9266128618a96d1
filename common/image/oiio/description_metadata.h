// rayfarm's own metadata (keys "rayfarm:…") for formats whose writers drop attributes they do
// not know (TIFF, JPEG): packed into the one free-text field both keep,
// ImageDescription, and unpacked from it when such a file is read.
#pragma once

#include <map>
#include <string>
#include <utility>
#include <vector>

namespace rayfarm::image {

// True for the keys that need packing: ours, which no format knows.
bool IsRayfarmKey(const std::string& key);

// One "key=value" line per entry, in the order given; backslashes and line breaks in values
// are escaped (\\, \n, \r) so that each entry stays one line.
std::string PackDescription(const std::vector<std::pair<std::string, std::string>>& entries);

// The entries of a description PackDescription wrote. Any other text (a description some
// other program wrote, a line that is not "rayfarm:key=value", a bad escape) gives nothing:
// a foreign description is never half-read as ours.
std::map<std::string, std::string> UnpackDescription(const std::string& description);

}  // namespace rayfarm::image
