#include "perception/small_morph.hpp"

#include <algorithm>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "brickkit/errors.hpp"

namespace brickkit::perception {

RowKernel RowKernel::Rect(int width, int height) {
  ThrowUnless(width % 2 == 1 && height % 2 == 1 && width > 0 && height > 0,
              "RowKernel::Rect: sides must be odd and positive");
  return {std::vector<int>(height, width / 2)};
}

RowKernel RowKernel::Ellipse(int size) {
  return From(cv::getStructuringElement(cv::MORPH_ELLIPSE, {size, size}));
}

RowKernel RowKernel::From(const cv::Mat& kernel) {
  ThrowUnless(kernel.type() == CV_8U && kernel.rows % 2 == 1 && kernel.cols % 2 == 1,
              "RowKernel::From: kernel must be CV_8U of odd size");
  const int c = kernel.cols / 2;
  RowKernel k;
  for (int y = 0; y < kernel.rows; ++y) {
    const uint8_t* row = kernel.ptr<uint8_t>(y);
    int first = -1, last = -1;
    for (int x = 0; x < kernel.cols; ++x) {
      if (!row[x]) continue;
      if (first < 0) first = x;
      ThrowUnless(last < 0 || last == x - 1, "RowKernel::From: a row has more than one run");
      last = x;
    }
    ThrowUnless(first < 0 || c - first == last - c, "RowKernel::From: a run is not centred");
    k.half_widths.push_back(first < 0 ? -1 : c - first);
  }
  return k;
}

namespace {

template <bool kMax>
inline uint8_t Op(uint8_t a, uint8_t b) {
  return kMax ? std::max(a, b) : std::min(a, b);
}

// a[i] = op(a[i], b[i]) for i < n: one long loop the compiler vectorises.
template <bool kMax>
void Combine(uint8_t* __restrict a, const uint8_t* __restrict b, size_t n) {
  for (size_t i = 0; i < n; ++i) a[i] = Op<kMax>(a[i], b[i]);
}

// The patch is copied into rows of stride W = cols + 2 R (R: the kernel's largest half-width)
// with R neutral pixels either side, so that both passes run as single loops over the whole
// buffer: a horizontal window never leaves its row's padding, and a vertical shift is a
// shift by whole rows. The values computed in the padding columns are never read back.
template <bool kMax>
void Morph(const cv::Mat& src, cv::Mat& dst, const RowKernel& kernel) {
  ThrowUnless(src.type() == CV_8UC1, "morphology: patch must be CV_8UC1");
  const uint8_t neutral = kMax ? 0 : 255;
  const int n = static_cast<int>(kernel.half_widths.size());
  const int c = n / 2;
  const int R =
      std::max(0, *std::max_element(kernel.half_widths.begin(), kernel.half_widths.end()));
  const int rows = src.rows, w = src.cols, W = w + 2 * R;
  const size_t total = size_t(rows) * W;
  thread_local std::vector<uint8_t> pad, out;
  thread_local std::vector<std::vector<uint8_t>> passes;
  thread_local std::vector<int> widths;
  pad.assign(total + 2 * R, neutral);
  for (int y = 0; y < rows; ++y) {
    const uint8_t* s = src.ptr<uint8_t>(y);
    std::copy(s, s + w, pad.begin() + size_t(y) * W + R);
  }
  // One horizontal pass per distinct half-width r: pass[y W + x] = op of the source row y
  // over columns x - r .. x + r.
  widths.clear();
  for (int r : kernel.half_widths) {
    if (r >= 0 && std::find(widths.begin(), widths.end(), r) == widths.end()) widths.push_back(r);
  }
  if (passes.size() < widths.size()) passes.resize(widths.size());
  for (size_t i = 0; i < widths.size(); ++i) {
    const int r = widths[i];
    std::vector<uint8_t>& h = passes[i];
    h.assign(pad.begin() + (R - r), pad.begin() + (R - r) + total);
    for (int o = R - r + 1; o <= R + r; ++o) Combine<kMax>(h.data(), pad.data() + o, total);
  }
  // The kernel's rows combined vertically: output row y takes pass row y + dy.
  out.assign(total, neutral);
  for (int i = 0; i < n; ++i) {
    const int r = kernel.half_widths[i], dy = i - c;
    const int y0 = std::max(0, -dy), y1 = std::min(rows, rows - dy);
    if (r < 0 || y0 >= y1) continue;
    const size_t pass = std::find(widths.begin(), widths.end(), r) - widths.begin();
    Combine<kMax>(out.data() + size_t(y0) * W, passes[pass].data() + size_t(y0 + dy) * W,
                  size_t(y1 - y0) * W);
  }
  dst.create(rows, w, CV_8U);
  for (int y = 0; y < rows; ++y) {
    std::copy(out.begin() + size_t(y) * W, out.begin() + size_t(y) * W + w, dst.ptr<uint8_t>(y));
  }
}

}  // namespace

void Erode(const cv::Mat& src, cv::Mat& dst, const RowKernel& kernel) {
  Morph<false>(src, dst, kernel);
}

void Dilate(const cv::Mat& src, cv::Mat& dst, const RowKernel& kernel) {
  Morph<true>(src, dst, kernel);
}

void Open(const cv::Mat& src, cv::Mat& dst, const RowKernel& kernel) {
  cv::Mat eroded;
  Erode(src, eroded, kernel);
  Dilate(eroded, dst, kernel);
}

void BlackHat(const cv::Mat& src, cv::Mat& dst, const RowKernel& kernel) {
  cv::Mat closed;
  Dilate(src, closed, kernel);
  Erode(closed, closed, kernel);
  cv::subtract(closed, src, dst);
}

}  // namespace brickkit::perception
