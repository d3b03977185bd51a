#pragma once
/// \file windowed_stream.h  The one window selection of the library's streams (scans, 3D frames,
/// PCL clouds): items arrive in order; each is handed over with the items around it once its
/// window is complete; memory holds at most window + after items between two pushes.

#include <algorithm>
#include <cstddef>
#include <deque>
#include <utility>
#include <vector>

namespace landscape {

/// \brief A sliding window over a stream of items.
///
/// An item's window is up to `window` other items: `before` = window / 2 before it and `after` =
/// the rest after it (online: all `window` before it, none after, so it is handed over as it
/// arrives). An item is handed over once `after` items followed it: at the stream's start its
/// window has fewer items before; at the end, where fewer follow, it takes more before (up to
/// `window` in all). The window lists the items before, nearest first (offset -1, -2, ...), then
/// those after (+1, +2, ...). With a stride s, the window's items lie s apart (offsets -s, -2s, ...,
/// +s, +2s, ...): the same number of items over s times the span.
template <typename T>
class WindowedStream {
 public:
  /// One window: the items and their offsets from the reference (-1: the one just before).
  struct Window {
    std::vector<const T*> items;
    std::vector<int> offsets;
  };

  WindowedStream(std::size_t window, bool online, std::size_t stride = 1)
      : window_(window),
        before_(online ? window : window / 2),
        after_(online ? 0 : window - window / 2),
        stride_(std::max<std::size_t>(1, stride)) {}

  /// Adds `item`; calls on_ready(reference, window) for every item whose window is now complete.
  template <typename F>
  void push(T item, F&& on_ready) {
    items_.push_back(std::move(item));
    while (next_ + after_ * stride_ < items_.size()) handOver(next_++, on_ready);
    trim();
  }

  /// The end of the stream: hands over the items still waiting, their windows as they are.
  template <typename F>
  void finish(F&& on_ready) {
    while (next_ < items_.size()) handOver(next_++, on_ready);
    trim();
  }

  std::size_t window() const { return window_; }
  std::size_t stride() const { return stride_; }

 private:
  template <typename F>
  void handOver(std::size_t position, F& on_ready) {
    const std::size_t have_before = position / stride_, have_after = (items_.size() - 1 - position) / stride_;
    std::size_t take_after = std::min(after_, have_after);
    const std::size_t take_before = std::min(have_before, window_ - take_after);
    take_after = std::min(have_after, window_ - take_before);
    Window w;
    for (std::size_t a = 1; a <= take_before; ++a) {
      w.items.push_back(&items_[position - a * stride_]);
      w.offsets.push_back(-static_cast<int>(a * stride_));
    }
    for (std::size_t a = 1; a <= take_after; ++a) {
      w.items.push_back(&items_[position + a * stride_]);
      w.offsets.push_back(static_cast<int>(a * stride_));
    }
    on_ready(items_[position], w);
  }

  /// Keeps the `before_` strides preceding the next item to hand over, plus after_ spare for the
  /// window at the stream's end (which borrows from before when there is nothing after).
  void trim() {
    while (next_ > (before_ + after_) * stride_) {
      items_.pop_front();
      --next_;
    }
  }

  std::size_t window_, before_, after_, stride_;
  std::deque<T> items_;
  std::size_t next_ = 0;  ///< index in items_ of the next item to hand over
};

}  // namespace landscape
