#include <gtest/gtest.h>
TEST(PackingPlaceholder, Builds) { SUCCEED(); }
