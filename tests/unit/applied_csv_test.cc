#include "probecal/io/applied_csv.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "csv_test_support.h"
#include "probecal/io/atomic_file.h"
#include "probecal/io/csv.h"

namespace probecal {
namespace {

// Rows read from `text`, which must parse.
DatasetRows Rows(const std::string& text) {
  DatasetRows rows;
  const Status status = ParseDatasetCsvRows(text, "in.csv", &rows);
  EXPECT_TRUE(status.ok()) << status.message();
  return rows;
}

// Tip centers (i, -i, 0.1) for each row.
AppliedColumns Tips(const DatasetRows& rows) {
  AppliedColumns applied;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const double v = static_cast<double>(i);
    applied.tip_in_machine.emplace_back(v, -v, 0.1);
  }
  return applied;
}

constexpr char kInput[] =
    "# scan\r\n"
    "label , sx,sy,sz,px,py,pz,orientation\r\n"
    "a,1,2,3,4,5,6,0\r\n"
    "\r\n"
    "b b, 1.50 ,2,3,4,5,6,1\r\n";

TEST(FormatAppliedCsvTest, RowsVerbatimThenTheTipCenters) {
  const DatasetRows rows = Rows(kInput);
  std::string csv;
  ASSERT_TRUE(FormatAppliedCsv(rows, Tips(rows), &csv).ok());
  EXPECT_EQ(csv,
            "label , sx,sy,sz,px,py,pz,orientation,x,y,z\n"
            "a,1,2,3,4,5,6,0,0,-0,0.1\n"
            "b b, 1.50 ,2,3,4,5,6,1,1,-1,0.1\n");
}

TEST(FormatAppliedCsvTest, SurfacePointsLeftEmptyWhereUndefined) {
  const DatasetRows rows = Rows(kInput);
  AppliedColumns applied = Tips(rows);
  applied.with_surface = true;
  applied.surface_in_machine = {{1.0 / 3.0, 2, 3},
                                {std::nan(""), 0, 0}};  // Undefined: unused.
  applied.surface_defined = {1, 0};
  std::string csv;
  ASSERT_TRUE(FormatAppliedCsv(rows, applied, &csv).ok());
  EXPECT_EQ(csv,
            "label , sx,sy,sz,px,py,pz,orientation,x,y,z,qx,qy,qz\n"
            "a,1,2,3,4,5,6,0,0,-0,0.1,0.3333333333333333,2,3\n"
            "b b, 1.50 ,2,3,4,5,6,1,1,-1,0.1,,,\n");
  // What it writes reads back: the same rows, then the new columns.
  DatasetRows back;
  ASSERT_TRUE(ParseDatasetCsvRows(csv, "out.csv", &back).ok());
  EXPECT_EQ(back.size(), rows.size());
  EXPECT_EQ(back.dataset.scale_in_machine, rows.dataset.scale_in_machine);
  EXPECT_EQ(back.columns.back(), "qz");
}

TEST(FormatAppliedCsvTest, HeaderOnlyGivesTheHeader) {
  const DatasetRows rows = Rows("sx,sy,sz,px,py,pz\n");
  std::string csv;
  ASSERT_TRUE(FormatAppliedCsv(rows, Tips(rows), &csv).ok());
  EXPECT_EQ(csv, "sx,sy,sz,px,py,pz,x,y,z\n");
}

TEST(FormatAppliedCsvTest, ColumnNamedLikeAnOutputIsRefused) {
  const DatasetRows rows = Rows("# c\nsx,sy,sz,px,py,pz,  qy\n1,2,3,4,5,6,7\n");
  std::string csv = "untouched";
  // Without surface points qy is free.
  EXPECT_TRUE(FormatAppliedCsv(rows, Tips(rows), &csv).ok());
  AppliedColumns applied = Tips(rows);
  applied.with_surface = true;
  applied.surface_in_machine = {{0, 0, 0}};
  applied.surface_defined = {1};
  csv = "untouched";
  const Status status = FormatAppliedCsv(rows, applied, &csv);
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(status.message(),
            "in.csv:2:21: column 'qy' clashes with an output column of "
            "probecal apply (x,y,z,qx,qy,qz); rename it");
  EXPECT_EQ(csv, "untouched");
  const DatasetRows with_x = Rows("sx,sy,sz,px,py,pz,x\n1,2,3,4,5,6,7\n");
  EXPECT_EQ(FormatAppliedCsv(with_x, Tips(with_x), &csv).message(),
            "in.csv:1:19: column 'x' clashes with an output column of "
            "probecal apply (x,y,z); rename it");
}

TEST(FormatAppliedCsvTest, NonFiniteValueNamesTheRow) {
  const DatasetRows rows = Rows(kInput);
  AppliedColumns applied = Tips(rows);
  applied.tip_in_machine[1].y() = std::numeric_limits<double>::infinity();
  std::string csv;
  const Status status = FormatAppliedCsv(rows, applied, &csv);
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(status.message(), "in.csv:5: the computed point is not finite");
  applied = Tips(rows);
  applied.with_surface = true;
  applied.surface_in_machine = {{std::nan(""), 0, 0}, {0, 0, 0}};
  applied.surface_defined = {1, 1};
  EXPECT_EQ(FormatAppliedCsv(rows, applied, &csv).message(),
            "in.csv:3: the computed point is not finite");
}

TEST(FormatAppliedCsvTest, LengthsThatDisagreeAreRefused) {
  const DatasetRows rows = Rows(kInput);
  AppliedColumns applied = Tips(rows);
  applied.tip_in_machine.pop_back();
  std::string csv;
  EXPECT_EQ(FormatAppliedCsv(rows, applied, &csv).message(),
            "FormatAppliedCsv: the rows and the applied columns differ in "
            "length");
  applied = Tips(rows);
  applied.with_surface = true;  // No surface points given.
  EXPECT_EQ(FormatAppliedCsv(rows, applied, &csv).code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(FormatAppliedCsv(rows, Tips(rows), nullptr).code(),
            StatusCode::kInvalidArgument);
}

TEST(WriteAppliedCsvTest, WritesWhatFormatGives) {
  const test::TempDir temp;
  const std::string& dir = temp.path();
  const DatasetRows rows = Rows(kInput);
  const std::string path = dir + "/out.csv";
  ASSERT_TRUE(WriteAppliedCsv(path, rows, Tips(rows)).ok());
  std::string written;
  ASSERT_TRUE(ReadFile(path, &written).ok());
  std::string formatted;
  ASSERT_TRUE(FormatAppliedCsv(rows, Tips(rows), &formatted).ok());
  EXPECT_EQ(written, formatted);
  // A refused format writes nothing.
  AppliedColumns bad = Tips(rows);
  bad.tip_in_machine.clear();
  EXPECT_FALSE(WriteAppliedCsv(dir + "/bad.csv", rows, bad).ok());
  EXPECT_FALSE(std::filesystem::exists(dir + "/bad.csv"));
}

}  // namespace
}  // namespace probecal
