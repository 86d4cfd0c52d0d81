// Tests of the file helpers: whole-file writes and the binary state encoding.
#include <gtest/gtest.h>

#include <sstream>

#include "skillab/io.hpp"
#include "test_util.hpp"

// An atomic write creates parent directories, replaces the old content, and leaves no temporary
// file.
TEST(Io, AtomicWriteReplacesWhole) {
  skillab::test::TempDir dir;
  const auto p = dir.path / "a" / "b.txt";
  skillab::write_file_atomic(p, "first");
  skillab::write_file_atomic(p, "second");
  EXPECT_EQ(skillab::read_file(p), "second");
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(p.parent_path())) files += (void(e), 1);
  EXPECT_EQ(files, 1);
}

// Values written by the state helpers read back exactly, and a wrong tag or truncation is an error.
TEST(Io, StateRoundTripAndErrors) {
  std::stringstream s;
  skillab::write_header(s, "incsfa", 2);
  skillab::write_f64(s, -0.1);
  const double v[3] = {1.0, 2.5, -3.0};
  skillab::write_doubles(s, v, 3);
  skillab::read_header(s, "incsfa", 2);
  EXPECT_EQ(skillab::read_f64(s), -0.1);
  double w[3];
  skillab::read_doubles(s, w, 3);
  EXPECT_EQ(w[1], 2.5);

  std::stringstream wrong;
  skillab::write_header(wrong, "roc", 1);
  EXPECT_THROW(skillab::read_header(wrong, "incsfa", 2), std::runtime_error);
  std::stringstream truncated(std::string("\x03\x00", 2));
  EXPECT_THROW(skillab::read_u64(truncated), std::runtime_error);
}

// CSV fields are quoted only when they must be, with inner quotes doubled (RFC 4180): an option
// name with a comma, a quote or a newline stays one field.
TEST(Io, CsvFieldQuotesWhatWouldSplitARow) {
  EXPECT_EQ(skillab::csv_field("random_walk"), "random_walk");
  EXPECT_EQ(skillab::csv_field("a,b\"c"), "\"a,b\"\"c\"");
  EXPECT_EQ(skillab::csv_field("two\nlines"), "\"two\nlines\"");
  EXPECT_EQ(skillab::csv_field(""), "");
}
