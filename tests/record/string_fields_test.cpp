// Fixed-length string fields (the events table): written by H5Writer and
// AsyncRecorder next to numeric columns, read back by H5Reader, exported to
// CSV and read by Debian's h5py.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <thread>

#include "drivebench/record/record.hpp"
#include "record_test_util.hpp"

namespace drivebench::record {
namespace {

TableSpec events_spec() {
  return {"drive0/events",
          {{"seq", FieldType::UInt64, "", ""},
           {"node", FieldType::String, "", "who", 8},
           {"code", FieldType::UInt64, "", ""},
           {"text", FieldType::String, "", "what", 20},
           {"t", FieldType::Float64, "s", ""}},
          {}};
}

const std::vector<std::string> kTexts = {"plant trip (0x1)", "exactly twenty bytes", "this one is longer than twenty bytes", "",
                                         "d\xc3\xa9" "faut, tension"};

std::vector<Cell> row(std::uint64_t i, const std::string& node, const std::string& text) {
  std::vector<Cell> r(row_cells(events_spec().fields));
  Cell* c = r.data();
  *c++ = u64(i);
  c += put_string(c, 8, node);
  *c++ = u64(100 + i);
  c += put_string(c, 20, text);
  *c = f64(0.5 * static_cast<double>(i));
  return r;
}

void check_rows(const H5Reader& r) {
  const auto seq = r.read_u64("drive0/events", "seq");
  const auto node = r.read_strings("drive0/events", "node");
  const auto code = r.read_u64("drive0/events", "code");
  const auto text = r.read_strings("drive0/events", "text");
  const auto t = r.read_f64("drive0/events", "t");
  ASSERT_EQ(seq.size(), kTexts.size());
  ASSERT_EQ(text.size(), kTexts.size());
  for (std::size_t i = 0; i < kTexts.size(); ++i) {
    EXPECT_EQ(seq[i], i);
    EXPECT_EQ(code[i], 100 + i);  // the numeric columns around the strings are not shifted
    EXPECT_EQ(t[i], 0.5 * static_cast<double>(i));
    EXPECT_EQ(node[i], i % 2 ? "controll" : "plant") << "row " << i;  // "controller" cut to the field's 8 bytes
    EXPECT_EQ(text[i], kTexts[i].substr(0, 20)) << "row " << i;
  }
}

std::vector<std::string> nodes() {
  std::vector<std::string> n;
  for (std::size_t i = 0; i < kTexts.size(); ++i) n.push_back(i % 2 ? "controller" : "plant");
  return n;
}

TEST(StringFields, RoundTripAcrossChunksWithCutAndEmptyTexts) {
  test::ScratchDir dir;
  const std::string path = dir.file("events.h5");
  {
    H5Writer w(path, {}, {.chunk_rows = 2});
    const int t = w.add_table(events_spec());
    w.start();
    for (std::size_t i = 0; i < kTexts.size(); ++i) w.append(t, row(i, nodes()[i], kTexts[i]));
  }
  H5Reader r(path);
  check_rows(r);
  const auto fields = r.fields("drive0/events");
  ASSERT_EQ(fields.size(), 5u);
  EXPECT_EQ(fields[1].type, FieldType::String);
  EXPECT_EQ(fields[1].length, 8u);
  EXPECT_EQ(fields[3].length, 20u);
  EXPECT_EQ(fields[3].description, "what");
  // "controller" is 10 bytes: cut to the node field's 8.
  auto n = r.read_strings("drive0/events", "node");
  EXPECT_EQ(n[1], "controll");
  EXPECT_EQ(r.read_strings("drive0/events", "text", 2, 1), std::vector<std::string>{"this one is longer t"});
  // Types are checked both ways, naming the field.
  try {
    r.read_f64("drive0/events", "text");
    FAIL() << "read a string as float64";
  } catch (const RecordError& e) {
    EXPECT_NE(std::string(e.what()).find("drive0/events/text' is string"), std::string::npos) << e.what();
  }
  EXPECT_THROW(r.read_strings("drive0/events", "seq"), RecordError);
  EXPECT_THROW(r.read_strings("drive0/events", "nope"), RecordError);
}

TEST(StringFields, ThroughTheAsyncRecorderQueue) {
  test::ScratchDir dir;
  const std::string path = dir.file("async.h5");
  {
    H5Writer w(path, {}, {.chunk_rows = 3});
    w.add_table({"drive0/x", {{"v", FieldType::Float64, "", ""}}, {}});
    const int t = w.add_table(events_spec());
    AsyncRecorder rec(std::move(w), 4, std::chrono::milliseconds(1));
    for (std::size_t i = 0; i < kTexts.size(); ++i) {
      const auto cells = row(i, nodes()[i], kTexts[i]);
      while (!rec.push(t, cells)) std::this_thread::yield();  // a 4-row queue: wait for the writer thread
      const Cell x[] = {f64(1.0)};
      while (!rec.push(0, x)) std::this_thread::yield();
    }
    // A row of the wrong width (field count instead of cell count) is refused.
    std::vector<Cell> short_row(5);
    EXPECT_FALSE(rec.push(t, short_row));
    rec.stop();
    EXPECT_EQ(rec.stats().rejected, 1u);
  }
  const H5Reader r(path);
  check_rows(r);
  EXPECT_EQ(r.rows("drive0/x"), kTexts.size());
}

TEST(StringFields, WriterRefusesBadLengthsAndRowWidths) {
  test::ScratchDir dir;
  H5Writer w(dir.file("bad.h5"), {});
  try {
    w.add_table({"drive0/e", {{"text", FieldType::String, "", "", 0}}, {}});
    FAIL() << "a zero-length string field was accepted";
  } catch (const RecordError& e) {
    EXPECT_NE(std::string(e.what()).find("string field 'text' needs a length"), std::string::npos) << e.what();
  }
  const int t = w.add_table(events_spec());
  w.start();
  std::vector<Cell> five(5);  // 5 fields, but the strings take 1 + 3 cells: 7
  EXPECT_THROW(w.append(t, five), RecordError);
}

TEST(StringFields, CsvExportQuotesTextAndH5pyReadsIt) {
  test::ScratchDir dir;
  const std::string path = dir.file("events.h5");
  {
    H5Writer w(path, {});
    const int t = w.add_table(events_spec());
    w.start();
    for (std::size_t i = 0; i < kTexts.size(); ++i) w.append(t, row(i, nodes()[i], kTexts[i]));
  }
  H5Reader r(path);
  const auto files = export_csv(r, dir.path() / "csv", {"events"});
  ASSERT_EQ(files.size(), 1u);
  std::ifstream in(files[0].path);
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_NE(ss.str().find("seq,node,code,text,t\n0,plant,100,plant trip (0x1),0\n"), std::string::npos) << ss.str();
  EXPECT_NE(ss.str().find("4,plant,104,\"d\xc3\xa9" "faut, tension\",2\n"), std::string::npos) << ss.str();

  FILE* probe = popen("/usr/bin/python3 -c 'import h5py' 2>/dev/null", "r");
  if (probe == nullptr || pclose(probe) != 0) GTEST_SKIP() << "Debian's /usr/bin/python3 with h5py not installed";
  const std::string cmd = "/usr/bin/python3 -c \"import h5py; f = h5py.File('" + path +
                          "', 'r'); print('|'.join(x.decode() for x in f['drive0/events/text'][:]))\" 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string out;
  char buf[512];
  while (std::size_t k = std::fread(buf, 1, sizeof buf, pipe)) out.append(buf, k);
  EXPECT_EQ(pclose(pipe), 0) << out;
  EXPECT_EQ(out, "plant trip (0x1)|exactly twenty bytes|this one is longer t||d\xc3\xa9" "faut, tension\n");
}

}  // namespace
}  // namespace drivebench::record
