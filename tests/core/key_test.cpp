// Tests of omnimapper/core/graph/key.h: construction, parse/print, ordering, hash.
#include "omnimapper/core/graph/key.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <sstream>
#include <unordered_set>
#include <vector>

namespace omnimapper::core {
namespace {

TEST(KeyTest, SymbolAndIndex) {
  constexpr Key k = X(42);
  static_assert(k.chr() == 'x' && k.index() == 42, "constexpr key");
  EXPECT_EQ(L(7).chr(), 'l');
  EXPECT_EQ(L(7).index(), 7u);
  EXPECT_EQ(V(3).chr(), 'v');
  EXPECT_EQ(B(1).chr(), 'b');
  EXPECT_EQ(Key('x', Key::kMaxIndex).index(), Key::kMaxIndex);
  EXPECT_EQ(Key('x', Key::kMaxIndex).chr(), 'x');
  EXPECT_EQ(Key::fromRaw(X(9).raw()), X(9));
  EXPECT_EQ(Key().raw(), 0u);
  EXPECT_NE(X(1), L(1));
  EXPECT_NE(X(1), X(2));
}

TEST(KeyTest, Print) {
  EXPECT_EQ(X(42).toString(), "x42");
  EXPECT_EQ(L(7).toString(), "l7");
  EXPECT_EQ(V(3).toString(), "v3");
  EXPECT_EQ(X(0).toString(), "x0");
  EXPECT_EQ(Key('x', Key::kMaxIndex).toString(), "x72057594037927935");
  std::ostringstream os;
  os << X(42) << ' ' << L(7);
  EXPECT_EQ(os.str(), "x42 l7");
}

TEST(KeyTest, Parse) {
  ASSERT_TRUE(Key::parse("x42").has_value());
  EXPECT_EQ(*Key::parse("x42"), X(42));
  EXPECT_EQ(*Key::parse("l7"), L(7));
  EXPECT_EQ(*Key::parse("v3"), V(3));
  EXPECT_EQ(*Key::parse("b0"), B(0));
  EXPECT_EQ(*Key::parse("x0"), X(0));
  EXPECT_EQ(*Key::parse("x007"), X(7));
  EXPECT_EQ(*Key::parse("x72057594037927935"), Key('x', Key::kMaxIndex));
  for (const Key k : {X(0), X(1), L(123456), V(99), B(5), Key('q', 1234567890123ULL)}) {
    const auto back = Key::parse(k.toString());
    ASSERT_TRUE(back.has_value()) << k.toString();
    EXPECT_EQ(*back, k);
  }
}

TEST(KeyTest, ParseRejectsBadText) {
  for (const char* bad :
       {"", "x", "42", "xx1", "x-1", "x+1", "x4a", "x 4", " x4", "x4 ", "1x", "x1.5", "-x1"}) {
    EXPECT_FALSE(Key::parse(bad).has_value()) << '"' << bad << '"';
  }
}

TEST(KeyTest, ParseRejectsIndexOverflow) {
  // 2^56 does not fit the index bits; masking it would alias x0.
  EXPECT_FALSE(Key::parse("x72057594037927936").has_value());
  EXPECT_FALSE(Key::parse("x99999999999999999999999").has_value());
}

TEST(KeyTest, Ordering) {
  EXPECT_LT(X(1), X(2));
  EXPECT_LT(X(2), X(10));  // numeric, not lexicographic
  EXPECT_FALSE(X(2) < X(2));
  // Ordered by symbol first, then index.
  EXPECT_LT(L(1000000), X(0));
  EXPECT_LT(B(5), L(0));
  std::vector<Key> keys = {X(10), L(2), X(2), V(1), L(1), X(1)};
  std::sort(keys.begin(), keys.end());
  EXPECT_EQ(keys, (std::vector<Key>{L(1), L(2), V(1), X(1), X(2), X(10)}));
  std::map<Key, int> m{{X(3), 3}, {X(1), 1}, {L(0), 0}};
  EXPECT_EQ(m.begin()->first, L(0));
}

TEST(KeyTest, HashSpreadsKeysThatDifferOnlyInSymbol) {
  std::hash<Key> h;
  EXPECT_EQ(h(X(5)), h(X(5)));
  EXPECT_NE(h(X(5)), h(L(5)));
  std::unordered_set<std::size_t> hashes;
  std::unordered_set<Key> keys;
  for (char c : {'x', 'l', 'v', 'b'}) {
    for (std::uint64_t i = 0; i < 5000; ++i) {
      hashes.insert(h(Key(c, i)));
      keys.insert(Key(c, i));
    }
  }
  EXPECT_EQ(hashes.size(), 20000u);
  EXPECT_EQ(keys.size(), 20000u);
  EXPECT_EQ(keys.count(L(4999)), 1u);
  EXPECT_EQ(keys.count(L(5000)), 0u);
  // Low bits (bucket index) are spread too: 20000 keys into 1024 buckets.
  std::vector<int> buckets(1024, 0);
  for (std::size_t v : hashes) ++buckets[v & 1023];
  EXPECT_LT(*std::max_element(buckets.begin(), buckets.end()), 60);
  EXPECT_GT(*std::min_element(buckets.begin(), buckets.end()), 0);
}

}  // namespace
}  // namespace omnimapper::core
