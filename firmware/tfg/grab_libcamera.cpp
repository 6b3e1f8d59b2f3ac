/*
 * grab_libcamera.cpp - the camera grab source (grab.h) through libcamera,
 * behind the C interface vox_grab_libcamera_open.
 *
 * One viewfinder stream in YUV420 at the requested size (the camera may
 * adjust it: the frames are the size validate() settles on).  A frame is
 * the Y plane, copied row by row past the stream's stride: the Pi's ISP
 * offers no 8-bit grey format, and luma is what a grey camera would give.
 * Completed requests are handed from libcamera's thread to the caller's
 * through a queue under a mutex; each is re-queued once its frame is
 * copied.
 *
 * libcamera 0.1 replaced generateConfiguration's std::vector<StreamRole>
 * (StreamRoles) with a Span<const StreamRole>: roles_for() gives the
 * argument each version wants (libcamera/version.h).
 */
#include <libcamera/libcamera.h>
#include <libcamera/version.h>

#include <sys/mman.h>

#include <array>
#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <type_traits>
#include <vector>

extern "C" {
#include "tfg/grab.h"
}

using namespace libcamera;

#define VOX_LC_AT_LEAST_0_1 (LIBCAMERA_VERSION_MAJOR > 0 || LIBCAMERA_VERSION_MINOR >= 1)

namespace {

constexpr unsigned kFrameWaitMs = 2000;
constexpr unsigned kDefaultW = 640, kDefaultH = 480;

/*
 * Both branches' argument types exist in every build, so the check below
 * keeps the >= 0.1 branch honest on a 0.0.3 machine too: 0.0.3 ships the
 * same Span (libcamera/base/span.h) that 0.1's generateConfiguration takes.
 */
using RolesSpan = std::array<StreamRole, 1>;
static_assert(std::is_constructible<Span<const StreamRole>, const RolesSpan &>::value,
	      "libcamera >= 0.1: generateConfiguration's Span<const StreamRole> takes our roles");
#if VOX_LC_AT_LEAST_0_1
using Roles = RolesSpan;
#else
using Roles = StreamRoles;
static_assert(std::is_same<StreamRoles, std::vector<StreamRole>>::value,
	      "libcamera 0.0.x: StreamRoles is a vector");
#endif

Roles roles_for(StreamRole r)
{
	return Roles{ r };
}

struct Plane {
	void *base = nullptr;       /* the mapping */
	size_t len = 0;
	const uint8_t *y = nullptr; /* the Y plane inside it */
};

struct Lc {
	std::unique_ptr<CameraManager> cm;
	std::shared_ptr<Camera> cam;
	std::unique_ptr<CameraConfiguration> cfg;
	std::unique_ptr<FrameBufferAllocator> alloc;
	std::vector<std::unique_ptr<Request>> requests;
	std::vector<Plane> planes;                 /* the Y plane of each request's buffer */
	Stream *stream = nullptr;
	uint32_t w = 0, h = 0, stride = 0;
	bool acquired = false, configured = false;
	std::mutex lock;
	std::condition_variable ready;
	std::deque<Request *> done;

	void completed(Request *r)
	{
		if (r->status() == Request::RequestCancelled)
			return;
		std::lock_guard<std::mutex> g(lock);
		done.push_back(r);
		ready.notify_one();
	}
};

int lc_fail(struct vox_err *err, int code, const char *what)
{
	return vox_err_set(err, code, "libcamera: %s", what);
}

/* Map the Y plane of every buffer and make one request per buffer. */
int lc_buffers(Lc *c, struct vox_err *err)
{
	const auto &bufs = c->alloc->buffers(c->stream);

	for (size_t i = 0; i < bufs.size(); i++) {
		const FrameBuffer::Plane &p = bufs[i]->planes()[0];
		void *m = mmap(nullptr, p.offset + p.length, PROT_READ, MAP_SHARED, p.fd.get(), 0);
		std::unique_ptr<Request> r = c->cam->createRequest(i);

		if (m == MAP_FAILED || !r || r->addBuffer(c->stream, bufs[i].get()) < 0) {
			if (m != MAP_FAILED)
				munmap(m, p.offset + p.length);
			return lc_fail(err, -EIO, "cannot map a frame buffer or make a request");
		}
		c->planes.push_back(Plane{ m, p.offset + p.length,
					   static_cast<const uint8_t *>(m) + p.offset });
		c->requests.push_back(std::move(r));
	}
	return 0;
}

/* One YUV420 viewfinder stream of about @w x @h, configured and allocated. */
int lc_configure(Lc *c, uint32_t w, uint32_t h, struct vox_err *err)
{
	c->cfg = c->cam->generateConfiguration(roles_for(StreamRole::Viewfinder));
	if (!c->cfg || c->cfg->size() != 1)
		return lc_fail(err, -EIO, "the camera offers no viewfinder stream");
	StreamConfiguration &sc = c->cfg->at(0);
	sc.pixelFormat = formats::YUV420;
	sc.size = Size(w, h);
	sc.bufferCount = 4;
	if (c->cfg->validate() == CameraConfiguration::Invalid)
		return lc_fail(err, -EIO, "no usable YUV stream");
	if (sc.pixelFormat != formats::YUV420 && sc.pixelFormat != formats::NV12 &&
	    sc.pixelFormat != formats::NV21 && sc.pixelFormat != formats::YUV422)
		return lc_fail(err, -ENOTSUP, "the camera gives no planar YUV format");
	if (c->cam->configure(c->cfg.get()) < 0)
		return lc_fail(err, -EIO, "the stream cannot be configured");
	c->configured = true;
	c->stream = sc.stream();
	c->w = sc.size.width;
	c->h = sc.size.height;
	c->stride = sc.stride;
	c->alloc = std::make_unique<FrameBufferAllocator>(c->cam);
	if (c->alloc->allocate(c->stream) < 0)
		return lc_fail(err, -ENOMEM, "no frame buffers");
	return lc_buffers(c, err);
}

void lc_close(void *priv)
{
	Lc *c = static_cast<Lc *>(priv);

	if (!c)
		return;
	for (Plane &p : c->planes)
		munmap(p.base, p.len);
	c->requests.clear();
	c->alloc.reset();
	if (c->acquired)
		c->cam->release();
	c->cam.reset();
	if (c->cm)
		c->cm->stop();
	delete c;
}

int lc_start(void *priv, struct vox_err *err)
{
	Lc *c = static_cast<Lc *>(priv);

	c->done.clear();
	if (c->cam->start() < 0)
		return lc_fail(err, -EIO, "the camera does not start");
	for (auto &r : c->requests) {
		r->reuse(Request::ReuseBuffers);
		if (c->cam->queueRequest(r.get()) < 0) {
			c->cam->stop();
			return lc_fail(err, -EIO, "a request cannot be queued");
		}
	}
	return 0;
}

int lc_frame(void *priv, uint8_t *out, struct vox_err *err)
{
	Lc *c = static_cast<Lc *>(priv);
	Request *r;

	{
		std::unique_lock<std::mutex> g(c->lock);
		if (!c->ready.wait_for(g, std::chrono::milliseconds(kFrameWaitMs),
				       [c] { return !c->done.empty(); }))
			return vox_err_set(err, -ETIMEDOUT, "libcamera: no frame within %u ms",
					   kFrameWaitMs);
		r = c->done.front();
		c->done.pop_front();
	}
	if (r->status() != Request::RequestComplete)
		return lc_fail(err, -EIO, "a frame failed");
	const uint8_t *y = c->planes[r->cookie()].y;
	for (uint32_t row = 0; row < c->h; row++)
		memcpy(out + (size_t)row * c->w, y + (size_t)row * c->stride, c->w);
	r->reuse(Request::ReuseBuffers);
	if (c->cam->queueRequest(r) < 0)
		return lc_fail(err, -EIO, "a request cannot be queued again");
	return 0;
}

void lc_stop(void *priv)
{
	Lc *c = static_cast<Lc *>(priv);

	c->cam->stop();
	std::lock_guard<std::mutex> g(c->lock);
	c->done.clear();
}

const struct vox_grab_ops lc_ops = {
	"libcamera", lc_start, lc_frame, lc_stop, lc_close,
};

/* "[ID][,WxH]" */
int lc_parse(const char *args, std::string *id, uint32_t *w, uint32_t *h, struct vox_err *err)
{
	std::string a(args);
	size_t comma = a.rfind(',');
	unsigned long vw, vh;
	char tail;

	*w = kDefaultW;
	*h = kDefaultH;
	*id = a.substr(0, comma);
	if (comma == std::string::npos)
		return 0;
	if (sscanf(a.c_str() + comma + 1, "%lux%lu%c", &vw, &vh, &tail) != 2 || !vw || !vh ||
	    vw > VOX_GRAB_DIM_MAX || vh > VOX_GRAB_DIM_MAX)
		return vox_err_set(err, -EINVAL, "libcamera: '%s' is not WxH (1..%u each)",
				   a.c_str() + comma + 1, VOX_GRAB_DIM_MAX);
	*w = (uint32_t)vw;
	*h = (uint32_t)vh;
	return 0;
}

/* The camera @id (empty: the first), acquired.  -ENODEV: none. */
int lc_camera(Lc *c, const std::string &id, struct vox_err *err)
{
	c->cm = std::make_unique<CameraManager>();
	if (c->cm->start() < 0) {
		c->cm.reset();
		return vox_err_set(err, -ENODEV, "libcamera: no camera (the camera manager "
				   "does not start)");
	}
	std::vector<std::shared_ptr<Camera>> cams = c->cm->cameras();
	if (cams.empty())
		return vox_err_set(err, -ENODEV, "libcamera: no camera");
	c->cam = id.empty() ? cams[0] : c->cm->get(id);
	if (!c->cam)
		return vox_err_set(err, -ENODEV, "libcamera: no camera '%s' (the first is '%s')",
				   id.c_str(), cams[0]->id().c_str());
	if (c->cam->acquire() < 0)
		return vox_err_set(err, -EBUSY, "libcamera: camera '%s' is in use",
				   c->cam->id().c_str());
	c->acquired = true;
	c->cam->requestCompleted.connect(c, &Lc::completed);
	return 0;
}

}  /* namespace */

extern "C" struct vox_grab *vox_grab_libcamera_open(const char *args, struct vox_err *err)
{
	Lc *c = new (std::nothrow) Lc;
	std::string id;
	uint32_t w, h;
	int rc;

	if (!c) {
		vox_err_set(err, -ENOMEM, "libcamera: no memory");
		errno = ENOMEM;
		return nullptr;
	}
	try {
		rc = lc_parse(args, &id, &w, &h, err);
		if (rc == 0)
			rc = lc_camera(c, id, err);
		if (rc == 0)
			rc = lc_configure(c, w, h, err);
	} catch (const std::exception &e) {
		rc = vox_err_set(err, -ENOMEM, "libcamera: %s", e.what());
	}
	if (rc) {
		lc_close(c);
		errno = -rc;
		return nullptr;
	}
	return vox_grab_new(&lc_ops, c, c->w, c->h, err);
}
