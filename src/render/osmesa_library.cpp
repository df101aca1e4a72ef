// libOSMesa opened at run time (render/osmesa_library.h).
#include "render/osmesa_library.h"

#include <dlfcn.h>

#include <string>

#include "pnsimp/errors.h"

namespace pnsimp {
namespace {

template <class F>
void look_up(void* handle, F& f, const char* name) {
    f = reinterpret_cast<F>(dlsym(handle, name));
    if (!f) throw Error(ErrorKind::Unsupported, std::string("render: libOSMesa has no ") + name);
}

}  // namespace

OsMesaLibrary::OsMesaLibrary(std::initializer_list<const char*> names) {
    std::string why = "no library named";
    for (const char* name : names) {
        handle_ = dlopen(name, RTLD_NOW | RTLD_LOCAL | RTLD_NODELETE);
        if (handle_) break;
        if (const char* e = dlerror()) why = e;
    }
    if (!handle_)
        throw Error(ErrorKind::Unsupported, "render: cannot load Mesa's off-screen OpenGL (" + why +
                                                "); on Debian it is the package libosmesa6");
    try {
        look_up(handle_, CreateContextExt, "OSMesaCreateContextExt");
        look_up(handle_, MakeCurrent, "OSMesaMakeCurrent");
        look_up(handle_, DestroyContext, "OSMesaDestroyContext");
        look_up(handle_, Viewport, "glViewport");
        look_up(handle_, MatrixMode, "glMatrixMode");
        look_up(handle_, LoadIdentity, "glLoadIdentity");
        look_up(handle_, Ortho, "glOrtho");
        look_up(handle_, ClearColor, "glClearColor");
        look_up(handle_, ClearDepth, "glClearDepth");
        look_up(handle_, Clear, "glClear");
        look_up(handle_, Enable, "glEnable");
        look_up(handle_, Disable, "glDisable");
        look_up(handle_, ShadeModel, "glShadeModel");
        look_up(handle_, DepthFunc, "glDepthFunc");
        look_up(handle_, PolygonOffset, "glPolygonOffset");
        look_up(handle_, LineWidth, "glLineWidth");
        look_up(handle_, EnableClientState, "glEnableClientState");
        look_up(handle_, VertexPointer, "glVertexPointer");
        look_up(handle_, ColorPointer, "glColorPointer");
        look_up(handle_, DrawArrays, "glDrawArrays");
        look_up(handle_, DrawElements, "glDrawElements");
        look_up(handle_, Finish, "glFinish");
    } catch (...) {
        dlclose(handle_);
        throw;
    }
}

OsMesaLibrary::~OsMesaLibrary() { dlclose(handle_); }

}  // namespace pnsimp
