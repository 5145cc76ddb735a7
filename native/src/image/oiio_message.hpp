/*
 * oiio_message.hpp — OpenImageIO's error text as the library's messages
 * carry it (internal, C++): on one line, without trailing spaces, so that a
 * caller's log or the add-on's report shows it whole. Shared by the image
 * files' readers (image_oiio.cpp), the textures (shading/texture_oiio.cpp) and
 * the executable's tile merge (native/cli/farm_merge.cpp).
 */
#ifndef SUNLIT_IMAGE_OIIO_MESSAGE_HPP
#define SUNLIT_IMAGE_OIIO_MESSAGE_HPP

#include <string>

namespace sunlit_oiio {

inline std::string one_line(std::string text)
{
    for (char &c : text)
        if (c == '\n' || c == '\r')
            c = ' ';
    while (!text.empty() && text.back() == ' ')
        text.pop_back();
    return text;
}

} // namespace sunlit_oiio

#endif
