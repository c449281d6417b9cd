// Renderer on OSMesa (Mesa llvmpipe): legacy fixed-function pipeline, silhouettes from buffer objects
// uploaded once per batch of views, shaded frames from client-side arrays.
// No gl* symbol is called directly: when glvnd's libGL/libOpenGL is in the process (Qt), those symbols
// bind to glvnd and silently do nothing (DESIGN.md), so every entry point comes from OSMesaGetProcAddress.
#define GL_GLEXT_PROTOTYPES  // declarations only, for decltype below; nothing links to them
#include <GL/osmesa.h>
#include <fmt/format.h>

#include <array>
#include <cmath>
#include <cstdlib>
#include <mutex>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "procspace/features/renderer.hpp"
#include "procspace/models/error.hpp"
#include "render_camera.hpp"

namespace procspace {
namespace {

static_assert(sizeof(Eigen::Vector3f) == 3 * sizeof(float), "positions are passed to GL as packed floats");
static_assert(sizeof(Eigen::Vector3i) == 3 * sizeof(GLuint), "triangles are passed to GL as packed indices");

// clang-format off
#define PROCSPACE_GL_FUNCTIONS(X)                                                                         \
  X(BindBuffer) X(BindFramebuffer) X(BindRenderbuffer) X(BufferData) X(CheckFramebufferStatus) X(Clear)   \
  X(ClearColor) X(ClipControl) X(Color3f) X(ColorMaterial) X(DeleteBuffers) X(DeleteFramebuffers)         \
  X(DeleteRenderbuffers) X(Disable) X(DisableClientState) X(DrawElements) X(Enable)                       \
  X(EnableClientState) X(Finish) X(FramebufferRenderbuffer) X(GenBuffers) X(GenFramebuffers)              \
  X(GenRenderbuffers) X(GetError) X(GetString) X(LightModelfv) X(LightModeli) X(Lightfv)                  \
  X(LoadIdentity) X(LoadMatrixf) X(Materialf) X(Materialfv) X(MatrixMode) X(NormalPointer)                \
  X(PixelStorei) X(ReadPixels) X(RenderbufferStorage) X(ShadeModel) X(VertexPointer) X(Viewport)
// clang-format on

// Function pointers of the current OSMesa context's GL; decltype only names gl.h's prototypes.
struct GlFunctions {
#define PROCSPACE_GL_MEMBER(name) decltype(&::gl##name) name = nullptr;
  PROCSPACE_GL_FUNCTIONS(PROCSPACE_GL_MEMBER)
#undef PROCSPACE_GL_MEMBER

  void load() {
#define PROCSPACE_GL_LOAD(name) name = resolve<decltype(name)>("gl" #name);
    PROCSPACE_GL_FUNCTIONS(PROCSPACE_GL_LOAD)
#undef PROCSPACE_GL_LOAD
  }

  template <typename F>
  static F resolve(const char* name) {
    const OSMESAproc proc = OSMesaGetProcAddress(name);
    if (proc == nullptr) throw Error(fmt::format("OSMesa does not provide the GL function '{}'", name));
    return reinterpret_cast<F>(proc);
  }
};

constexpr int kSupersample = 2;  // shaded frames are rendered at 2x and downsampled (antialiasing)
constexpr float kShadedMargin = 1.05f;

// Linear [0,1] -> sRGB byte: material colours and lighting are linear.
uint8_t linear_to_srgb(float c) {
  c = std::clamp(c, 0.0f, 1.0f);
  const float s = c <= 0.0031308f ? 12.92f * c : 1.055f * std::pow(c, 1.0f / 2.4f) - 0.055f;
  return static_cast<uint8_t>(std::lround(255.0f * s));
}

// llvmpipe reads LP_NUM_THREADS once, when the process's first context makes its screen (default: as many
// rasterizer threads a context as cores). Unless the user set it: none, each context rasterizes
// on its calling thread, so that feature workers, one a core, do not hand every view over to rasterizer
// threads that compete with the other workers (docs/BENCHMARKS.md, "Features, round 2").
void default_llvmpipe_threads() {
  static std::once_flag once;
  std::call_once(once, [] { setenv("LP_NUM_THREADS", "0", /*overwrite=*/0); });
}

class OsMesaRenderer final : public Renderer {
 public:
  OsMesaRenderer() {
    default_llvmpipe_threads();
    const int attributes[] = {OSMESA_FORMAT,
                              OSMESA_RGBA,
                              OSMESA_DEPTH_BITS,
                              24,
                              OSMESA_STENCIL_BITS,
                              0,
                              OSMESA_PROFILE,
                              OSMESA_COMPAT_PROFILE,
                              0};
    context_ = OSMesaCreateContextAttribs(attributes, nullptr);
    if (context_ == nullptr)
      throw Error(
          "OSMesa could not create an RGBA compatibility-profile context with a 24-bit depth buffer "
          "(is Mesa's libOSMesa with llvmpipe installed?)");
    try {
      bind(1, 1);
      gl_.load();
      gl_.GenBuffers(2, buffers_.data());
    } catch (...) {
      OSMesaDestroyContext(context_);
      throw;
    }
    for (int i = 0; i < 256; ++i) srgb_lut_[i] = linear_to_srgb(static_cast<float>(i) / 255.0f);
    // Clear byte whose sRGB value is closest to the requested background.
    for (int i = 0; i < 256; ++i)
      if (std::abs(srgb_lut_[i] - kShadedBackground) < std::abs(srgb_lut_[background_] - kShadedBackground))
        background_ = static_cast<uint8_t>(i);
  }

  ~OsMesaRenderer() override {
    if (OSMesaMakeCurrent(context_, buffer_.data(), GL_UNSIGNED_BYTE, bound_width_, bound_height_)) {
      gl_.DeleteBuffers(2, buffers_.data());
      release_targets();
    }
    OSMesaMakeCurrent(nullptr, nullptr, GL_UNSIGNED_BYTE, 0, 0);
    OSMesaDestroyContext(context_);
  }

  OsMesaRenderer(const OsMesaRenderer&) = delete;
  OsMesaRenderer& operator=(const OsMesaRenderer&) = delete;

  Image silhouette(const Mesh& mesh, const View& view, int size) override {
    return std::move(silhouettes(mesh, {view}, size).front());
  }

  // The mesh is validated and uploaded to buffer objects once, then drawn once per view, each view into its
  // own framebuffer object of the same size: llvmpipe rasterizes a view while the next one is set up, and
  // only the read-backs wait. Mesa keeps a window framebuffer top row first and a framebuffer object bottom
  // row first; with the clip origin at the upper left (glClipControl) Mesa flips the viewport and the
  // fill rule of a framebuffer object as it does the window framebuffer's, so pixel for pixel (edges through
  // pixel centres included) a view comes out as it did there, top row first.
  std::vector<Image> silhouettes(const Mesh& mesh, const std::vector<View>& views, int size) override {
    render::check_size(size, size, "silhouette");
    const render::BoundingSphere sphere = render::bounding_sphere(mesh);
    std::vector<render::Camera> cameras;
    for (View view : views) {
      view.orthographic = true;
      cameras.push_back(render::fit_camera(view, sphere, size, size, 1.0f));
    }
    bind(size, size);
    prepare_targets(views.size(), size);
    gl_.BindBuffer(GL_ARRAY_BUFFER, buffers_[0]);
    gl_.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(sizeof(Eigen::Vector3f) * mesh.vertex_count()),
                   mesh.positions.data(), GL_STREAM_DRAW);
    gl_.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, buffers_[1]);
    gl_.BufferData(GL_ELEMENT_ARRAY_BUFFER,
                   static_cast<GLsizeiptr>(sizeof(Eigen::Vector3i) * mesh.triangle_count()),
                   mesh.triangles.data(), GL_STREAM_DRAW);
    gl_.ClipControl(GL_UPPER_LEFT, GL_NEGATIVE_ONE_TO_ONE);
    for (size_t v = 0; v < cameras.size(); ++v) {
      gl_.BindFramebuffer(GL_FRAMEBUFFER, framebuffers_[v]);
      begin_frame(cameras[v], 0.0f);
      gl_.Disable(GL_DEPTH_TEST);
      gl_.Disable(GL_LIGHTING);
      gl_.DisableClientState(GL_NORMAL_ARRAY);
      gl_.Color3f(1.0f, 1.0f, 1.0f);
      gl_.VertexPointer(3, GL_FLOAT, 0, nullptr);  // offset 0 in the bound array buffer
      gl_.DrawElements(GL_TRIANGLES, static_cast<GLsizei>(3 * mesh.triangle_count()), GL_UNSIGNED_INT,
                       nullptr);
    }
    gl_.ClipControl(GL_LOWER_LEFT, GL_NEGATIVE_ONE_TO_ONE);
    std::vector<Image> masks;
    std::vector<uint8_t> red(size_t(size) * size);
    gl_.PixelStorei(GL_PACK_ALIGNMENT, 1);
    for (size_t v = 0; v < cameras.size(); ++v) {
      gl_.BindFramebuffer(GL_READ_FRAMEBUFFER, framebuffers_[v]);
      gl_.ReadPixels(0, 0, size, size, GL_RED, GL_UNSIGNED_BYTE, red.data());
      Image& mask = masks.emplace_back(size, size, 1);
      for (size_t i = 0; i < red.size(); ++i) mask.pixels[i] = red[i] >= 128 ? 255 : 0;  // top row first
    }
    // Release the storage and leave client-side arrays and the window framebuffer for shaded().
    gl_.BufferData(GL_ARRAY_BUFFER, 0, nullptr, GL_STREAM_DRAW);
    gl_.BufferData(GL_ELEMENT_ARRAY_BUFFER, 0, nullptr, GL_STREAM_DRAW);
    gl_.BindBuffer(GL_ARRAY_BUFFER, 0);
    gl_.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, 0);
    gl_.BindFramebuffer(GL_FRAMEBUFFER, 0);
    end_frame("silhouette");
    return masks;
  }

  Image shaded(const Mesh& mesh, const View& view, int width, int height) override {
    render::check_size(width, height, "shaded image");
    const render::BoundingSphere sphere = render::bounding_sphere(mesh);
    const render::Camera camera = render::fit_camera(view, sphere, width, height, kShadedMargin);
    const int w = kSupersample * width, h = kSupersample * height;
    bind(w, h);
    begin_frame(camera, background_ / 255.0f);
    gl_.BindBuffer(GL_ARRAY_BUFFER, 0);  // client-side arrays, even if a silhouette batch threw midway
    gl_.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, 0);
    gl_.BindFramebuffer(GL_FRAMEBUFFER, 0);
    set_lights(camera);
    gl_.EnableClientState(GL_NORMAL_ARRAY);
    gl_.VertexPointer(3, GL_FLOAT, 0, mesh.positions.data());
    gl_.NormalPointer(GL_FLOAT, 0, mesh.normals.data());
    draw_parts(mesh);
    end_frame("shaded image");

    const cv::Mat rgba(h, w, CV_8UC4, buffer_.data());
    cv::Mat rgb, small;
    cv::cvtColor(rgba, rgb, cv::COLOR_RGBA2RGB);
    cv::resize(rgb, small, cv::Size(width, height), 0, 0, cv::INTER_AREA);  // average in linear light
    cv::LUT(small, cv::Mat(1, 256, CV_8U, srgb_lut_.data()), small);
    Image out(width, height, 3);
    for (int y = 0; y < height; ++y)
      std::copy_n(small.ptr<uint8_t>(y), size_t(3) * width, &out.pixels[size_t(3) * y * width]);
    return out;
  }

  std::string info() override {
    bind(bound_width_, bound_height_);
    const auto text = [&](GLenum name) {
      const GLubyte* s = gl_.GetString(name);
      return s == nullptr ? std::string("(null)") : std::string(reinterpret_cast<const char*>(s));
    };
    return fmt::format("OSMesa; {}; {}", text(GL_RENDERER), text(GL_VERSION));
  }

 private:
  // Makes this context current on the calling thread with a width x height colour buffer.
  void bind(int width, int height) {
    if (OSMesaGetCurrentContext() == context_ && width == bound_width_ && height == bound_height_) return;
    buffer_.assign(size_t(4) * width * height, 0);
    if (!OSMesaMakeCurrent(context_, buffer_.data(), GL_UNSIGNED_BYTE, width, height))
      throw Error(fmt::format("OSMesa could not bind a {}x{} colour buffer", width, height));
    OSMesaPixelStore(OSMESA_Y_UP, 0);  // row 0 of buffer_ is the top row
    bound_width_ = width;
    bound_height_ = height;
  }

  // One framebuffer object with an RGBA8 renderbuffer a view, `size` square, made when the count or size
  // changes.
  void prepare_targets(size_t count, int size) {
    if (framebuffers_.size() == count && target_size_ == size) return;
    release_targets();
    framebuffers_.resize(count);
    renderbuffers_.resize(count);
    gl_.GenFramebuffers(static_cast<GLsizei>(count), framebuffers_.data());
    gl_.GenRenderbuffers(static_cast<GLsizei>(count), renderbuffers_.data());
    target_size_ = size;
    for (size_t v = 0; v < count; ++v) {
      gl_.BindRenderbuffer(GL_RENDERBUFFER, renderbuffers_[v]);
      gl_.RenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, size, size);
      gl_.BindFramebuffer(GL_FRAMEBUFFER, framebuffers_[v]);
      gl_.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, renderbuffers_[v]);
      if (gl_.CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
        gl_.BindFramebuffer(GL_FRAMEBUFFER, 0);
        release_targets();
        throw Error(fmt::format("OSMesa cannot render silhouettes into a {}x{} RGBA8 framebuffer object",
                                size, size));
      }
    }
    gl_.BindRenderbuffer(GL_RENDERBUFFER, 0);
    gl_.BindFramebuffer(GL_FRAMEBUFFER, 0);
  }

  void release_targets() {
    if (framebuffers_.empty()) return;
    gl_.DeleteFramebuffers(static_cast<GLsizei>(framebuffers_.size()), framebuffers_.data());
    gl_.DeleteRenderbuffers(static_cast<GLsizei>(renderbuffers_.size()), renderbuffers_.data());
    framebuffers_.clear();
    renderbuffers_.clear();
    target_size_ = 0;
  }

  void begin_frame(const render::Camera& camera, float background) {
    gl_.Viewport(0, 0, bound_width_, bound_height_);
    gl_.ClearColor(background, background, background, 1.0f);
    gl_.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    gl_.Disable(GL_CULL_FACE);  // leaves are single quads, containers are open: both faces show
    gl_.MatrixMode(GL_PROJECTION);
    gl_.LoadMatrixf(camera.projection.data());
    gl_.MatrixMode(GL_MODELVIEW);
    gl_.LoadMatrixf(camera.model_view.data());
    gl_.EnableClientState(GL_VERTEX_ARRAY);
  }

  void end_frame(const char* what) {
    gl_.Finish();
    const GLenum error = gl_.GetError();
    if (error != GL_NO_ERROR)
      throw Error(fmt::format("OpenGL error 0x{:04x} while rendering a {}", error, what));
  }

  // Two directional lights fixed to the camera (key from the upper left, fill from the right) and ambient;
  // Lambert diffuse from the part colour plus a weak white Blinn-Phong highlight, lit on both faces.
  void set_lights(const render::Camera& camera) {
    gl_.Enable(GL_DEPTH_TEST);
    gl_.Enable(GL_LIGHTING);
    gl_.Enable(GL_LIGHT0);
    gl_.Enable(GL_LIGHT1);
    gl_.ShadeModel(GL_SMOOTH);
    gl_.LightModeli(GL_LIGHT_MODEL_TWO_SIDE, GL_TRUE);
    const std::array<float, 4> ambient{0.18f, 0.18f, 0.18f, 1.0f};
    gl_.LightModelfv(GL_LIGHT_MODEL_AMBIENT, ambient.data());
    gl_.MatrixMode(GL_MODELVIEW);
    gl_.LoadIdentity();  // light positions below are in eye space
    const std::array<float, 4> key_position{-0.45f, 0.65f, 0.62f, 0.0f}, key_color{0.75f, 0.75f, 0.72f, 1.0f};
    const std::array<float, 4> fill_position{0.7f, -0.1f, 0.7f, 0.0f}, fill_color{0.28f, 0.29f, 0.32f, 1.0f};
    const std::array<float, 4> none{0.0f, 0.0f, 0.0f, 1.0f};
    gl_.Lightfv(GL_LIGHT0, GL_POSITION, key_position.data());
    gl_.Lightfv(GL_LIGHT0, GL_DIFFUSE, key_color.data());
    gl_.Lightfv(GL_LIGHT0, GL_SPECULAR, key_color.data());
    gl_.Lightfv(GL_LIGHT0, GL_AMBIENT, none.data());
    gl_.Lightfv(GL_LIGHT1, GL_POSITION, fill_position.data());
    gl_.Lightfv(GL_LIGHT1, GL_DIFFUSE, fill_color.data());
    gl_.Lightfv(GL_LIGHT1, GL_SPECULAR, none.data());
    gl_.Lightfv(GL_LIGHT1, GL_AMBIENT, none.data());
    gl_.LoadMatrixf(camera.model_view.data());
    const std::array<float, 4> specular{0.22f, 0.22f, 0.22f, 1.0f};
    gl_.Materialfv(GL_FRONT_AND_BACK, GL_SPECULAR, specular.data());
    gl_.Materialf(GL_FRONT_AND_BACK, GL_SHININESS, 40.0f);
    gl_.ColorMaterial(GL_FRONT_AND_BACK, GL_AMBIENT_AND_DIFFUSE);
    gl_.Enable(GL_COLOR_MATERIAL);
  }

  // One draw per part present, in its material colour.
  void draw_parts(const Mesh& mesh) {
    for (auto& indices : part_indices_) indices.clear();
    for (size_t t = 0; t < mesh.triangle_count(); ++t) {
      auto& indices = part_indices_[static_cast<int>(mesh.parts[t])];
      const Eigen::Vector3i& tri = mesh.triangles[t];
      indices.insert(indices.end(),
                     {static_cast<GLuint>(tri[0]), static_cast<GLuint>(tri[1]), static_cast<GLuint>(tri[2])});
    }
    for (int part = 0; part < kPartCount; ++part) {
      const auto& indices = part_indices_[part];
      if (indices.empty()) continue;
      const auto& color = material(static_cast<Part>(part)).color;
      gl_.Color3f(color[0], color[1], color[2]);
      gl_.DrawElements(GL_TRIANGLES, static_cast<GLsizei>(indices.size()), GL_UNSIGNED_INT, indices.data());
    }
  }

  OSMesaContext context_ = nullptr;
  GlFunctions gl_;
  std::vector<uint8_t> buffer_;  // RGBA colour buffer the context renders into
  int bound_width_ = 0, bound_height_ = 0;
  std::array<GLuint, 2> buffers_{};                   // vertex and index buffer objects for silhouettes
  std::vector<GLuint> framebuffers_, renderbuffers_;  // a silhouette target a view
  int target_size_ = 0;
  std::array<std::vector<GLuint>, kPartCount> part_indices_;
  std::array<uint8_t, 256> srgb_lut_{};
  uint8_t background_ = 0;  // linear clear value that maps to kShadedBackground
};

}  // namespace

std::unique_ptr<Renderer> make_offscreen_renderer() {
  return std::make_unique<OsMesaRenderer>();
}

}  // namespace procspace
