// Mesa's off-screen OpenGL, loaded when a picture is drawn rather than linked (internal).
// libOSMesa brings LLVM, whose loading and static constructors took some 45 ms and 3,200 page
// faults at the start of every pnsimp command, rendering or not (docs/performance.md, "Startup").
#pragma once
#include <GL/gl.h>
#include <GL/osmesa.h>

#include <initializer_list>

namespace pnsimp {

/// The OSMesa and GL 1.x functions the renderer calls, looked up in libOSMesa (opened with
/// RTLD_NODELETE, so that closing it never unloads LLVM only to load it again at the next
/// picture). Throws Error(Unsupported) naming the library and its Debian package where it
/// cannot be opened or lacks a function.
class OsMesaLibrary {
public:
    /// Debian's libosmesa6 by its runtime name, then the development link (other systems).
    OsMesaLibrary() : OsMesaLibrary({"libOSMesa.so.8", "libOSMesa.so"}) {}
    /// The first of `names` that opens (the tests name ones that do not, or lack the functions).
    explicit OsMesaLibrary(std::initializer_list<const char*> names);
    ~OsMesaLibrary();
    OsMesaLibrary(const OsMesaLibrary&) = delete;
    OsMesaLibrary& operator=(const OsMesaLibrary&) = delete;

    decltype(&::OSMesaCreateContextExt) CreateContextExt;
    decltype(&::OSMesaMakeCurrent) MakeCurrent;
    decltype(&::OSMesaDestroyContext) DestroyContext;
    decltype(&::glViewport) Viewport;
    decltype(&::glMatrixMode) MatrixMode;
    decltype(&::glLoadIdentity) LoadIdentity;
    decltype(&::glOrtho) Ortho;
    decltype(&::glClearColor) ClearColor;
    decltype(&::glClearDepth) ClearDepth;
    decltype(&::glClear) Clear;
    decltype(&::glEnable) Enable;
    decltype(&::glDisable) Disable;
    decltype(&::glShadeModel) ShadeModel;
    decltype(&::glDepthFunc) DepthFunc;
    decltype(&::glPolygonOffset) PolygonOffset;
    decltype(&::glLineWidth) LineWidth;
    decltype(&::glEnableClientState) EnableClientState;
    decltype(&::glVertexPointer) VertexPointer;
    decltype(&::glColorPointer) ColorPointer;
    decltype(&::glDrawArrays) DrawArrays;
    decltype(&::glDrawElements) DrawElements;
    decltype(&::glFinish) Finish;

private:
    void* handle_ = nullptr;
};

}  // namespace pnsimp
