/*
 * A program that knows only the installed headers and library
 * (install_check.cmake): it includes the one header users write, and checks
 * that the header it was compiled with and the library agree.
 */
#include <sunlit.h>

#include <stdio.h>

int main(void)
{
    size_t size = 0;
    if (sunlit_version_number() != SUNLIT_VERSION_NUMBER) {
        printf("header %d, library %u\n", SUNLIT_VERSION_NUMBER, sunlit_version_number());
        return 1;
    }
    if (sunlit_struct_layout("sunlit_render_params", &size, NULL, NULL) != SUNLIT_OK ||
        size != sizeof(sunlit_render_params)) {
        printf("sunlit_render_params: %zu bytes here, %zu in the library\n",
               sizeof(sunlit_render_params), size);
        return 1;
    }
    return 0;
}
