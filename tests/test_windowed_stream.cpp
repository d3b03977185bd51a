// The one window selection of the scan, frame and cloud streams (core/windowed_stream.h).
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "landscape/core/windowed_stream.h"

namespace landscape {
namespace {

/// "item: offset=item ..." for every hand-over of a stream of `n` integers.
std::vector<std::string> handOvers(std::size_t window, bool online, int n, std::size_t stride = 1) {
  WindowedStream<int> stream(window, online, stride);
  std::vector<std::string> out;
  auto record = [&](const int& item, const WindowedStream<int>::Window& w) {
    std::string line = std::to_string(item) + ":";
    for (std::size_t k = 0; k < w.items.size(); ++k)
      line += " " + std::to_string(w.offsets[k]) + "=" + std::to_string(*w.items[k]);
    out.push_back(line);
  };
  for (int i = 0; i < n; ++i) stream.push(i, record);
  stream.finish(record);
  return out;
}

TEST(WindowedStream, OfflineTakesHalfBeforeAndTheRestAfterBorrowingAtTheEnd) {
  const std::vector<std::string> expected = {
      "0: 1=1 2=2",  // handed over when item 2 arrives: nothing before it
      "1: -1=0 1=2 2=3",
      "2: -1=1 -2=0 1=3 2=4",
      "3: -1=2 -2=1 1=4 2=5",
      "4: -1=3 -2=2 -3=1 1=5",  // one after: three before
      "5: -1=4 -2=3 -3=2 -4=1"};
  EXPECT_EQ(handOvers(4, false, 6), expected);
}

TEST(WindowedStream, AStrideSpreadsTheSameNumberOfItemsOverItsMultipleOfTheSpan) {
  const std::vector<std::string> expected = {"0: 2=2 4=4",
                                             "1: 2=3 4=5",
                                             "2: -2=0 2=4 4=6",
                                             "3: -2=1 2=5 4=7",
                                             "4: -2=2 -4=0 2=6 4=8",
                                             "5: -2=3 -4=1 2=7",  // one after: borrows before
                                             "6: -2=4 -4=2 -6=0 2=8",
                                             "7: -2=5 -4=3 -6=1",
                                             "8: -2=6 -4=4 -6=2 -8=0"};
  EXPECT_EQ(handOvers(4, false, 9, 2), expected);
  EXPECT_EQ(handOvers(2, true, 4, 2), (std::vector<std::string>{"0:", "1:", "2: -2=0", "3: -2=1"}));
}

TEST(WindowedStream, OnlineHandsEachItemOverAsItArrivesWithTheLastOnesNearestFirst) {
  const std::vector<std::string> expected = {"0:", "1: -1=0", "2: -1=1 -2=0", "3: -1=2 -2=1"};
  EXPECT_EQ(handOvers(2, true, 4), expected);
}

TEST(WindowedStream, AStreamShorterThanTheWindowGivesWhatItHas) {
  const std::vector<std::string> expected = {"0: 1=1", "1: -1=0"};
  EXPECT_EQ(handOvers(20, false, 2), expected);
  EXPECT_EQ(handOvers(0, false, 2), (std::vector<std::string>{"0:", "1:"}));
}

TEST(WindowedStream, MemoryHoldsOneWindow) {
  // items count the live ones: after a push the stream holds the before + after items kept for
  // the windows (6) and the after items waiting for theirs (3)
  struct Counted {
    int* live;
    explicit Counted(int* l) : live(l) { ++*live; }
    Counted(Counted&& o) noexcept : live(o.live) { o.live = nullptr; }
    Counted& operator=(Counted&&) = delete;
    ~Counted() {
      if (live) --*live;
    }
  };
  int live = 0, most = 0;
  WindowedStream<Counted> stream(6, false);
  for (int i = 0; i < 100; ++i) {
    stream.push(Counted(&live), [](const Counted&, const WindowedStream<Counted>::Window&) {});
    most = std::max(most, live);
  }
  EXPECT_EQ(most, 9);
}

}  // namespace
}  // namespace landscape
