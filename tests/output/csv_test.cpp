#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "output/atomic_file.hpp"
#include "output/csv.hpp"
#include "output/csv_compare.hpp"

namespace trajopt::output {

TEST(Csv, DoublesRoundTripBitForBit) {
  for (double v : {0.1, 1.0 / 3.0, -2.5e-300, 6.02214076e23, 4.2828314e13, 5e-324}) {
    const std::string s = format_double(v);
    EXPECT_EQ(std::strtod(s.c_str(), nullptr), v) << s;
  }
  EXPECT_EQ(format_double(std::nan("")), "nan");
  EXPECT_EQ(format_double(-HUGE_VAL), "-inf");
}

TEST(Csv, QuotesPerRfc4180) {
  EXPECT_EQ(quote_field("plain"), "plain");
  EXPECT_EQ(quote_field("a,b"), "\"a,b\"");
  EXPECT_EQ(quote_field("say \"hi\""), "\"say \"\"hi\"\"\"");
  EXPECT_EQ(quote_field("two\nlines"), "\"two\nlines\"");
}

TEST(Csv, TableWritesHeaderAndRowsWithCrlf) {
  CsvTable t({"t_s", "event", "detail"});
  t.add(1.5).add("burnout").add("stage 1, main engine");
  t.end_row();
  EXPECT_EQ(t.text(), "t_s,event,detail\r\n1.5,burnout,\"stage 1, main engine\"\r\n");
  EXPECT_EQ(t.rows(), 1u);
}

TEST(Csv, RaggedRowIsALogicError) {
  CsvTable t({"a", "b"});
  t.add(1.0);
  EXPECT_THROW(t.end_row(), std::logic_error);
  t.add(2.0);
  EXPECT_THROW(t.add(3.0), std::logic_error);
}

TEST(Csv, ParseInvertsWrite) {
  CsvTable t({"name", "value"});
  t.add("x, \"quoted\"\nline").add(0.1);
  t.end_row();
  t.add("").add(-3.0);
  t.end_row();
  const auto doc = parse_csv(t.text());
  ASSERT_EQ(doc.header, (std::vector<std::string>{"name", "value"}));
  ASSERT_EQ(doc.rows.size(), 2u);
  EXPECT_EQ(doc.rows[0][0], "x, \"quoted\"\nline");
  EXPECT_EQ(doc.rows[0][1], "0.10000000000000001");
  EXPECT_EQ(doc.rows[1][0], "");
}

TEST(Csv, ParseRejectsRaggedAndUnterminated) {
  EXPECT_THROW(parse_csv("a,b\n1,2,3\n"), std::runtime_error);
  EXPECT_THROW(parse_csv("a,b\n\"1,2\n"), std::runtime_error);
}

TEST(Csv, DataTableLinesSkipCommentsAndBlanksAndKeepLineNumbers) {
  const auto lines = csv_lines("# thrust table\r\n\n t_s , thrust_n\r\n0,  1e3\n\"1,5\",\"2\"\n  # end\n3");
  ASSERT_EQ(lines.size(), 4u);
  EXPECT_EQ(lines[0].line, 3);
  EXPECT_EQ(lines[0].cells, (std::vector<std::string>{"t_s", "thrust_n"}));
  EXPECT_EQ(lines[1].line, 4);
  EXPECT_EQ(lines[1].cells, (std::vector<std::string>{"0", "1e3"}));
  EXPECT_EQ(lines[2].cells, (std::vector<std::string>{"1,5", "2"}));  // a quoted comma stays in its cell
  EXPECT_EQ(lines[3].line, 7);
  EXPECT_EQ(lines[3].cells, (std::vector<std::string>{"3"}));
}

TEST(Csv, ANumberIsTheWholeCell) {
  EXPECT_EQ(parse_number(" 2.5 "), 2.5);
  EXPECT_EQ(parse_number("+1e3"), 1000.0);
  EXPECT_EQ(parse_number("-0.125"), -0.125);
  EXPECT_TRUE(std::isinf(*parse_number("inf")));
  EXPECT_TRUE(std::isnan(*parse_number("nan")));
  for (const char* bad : {"", " ", "1e3x", "x1", "+-1", "++1", "1 2", "0x10", "1,5", "1e400"})
    EXPECT_FALSE(parse_number(bad).has_value()) << "'" << bad << "'";
}

TEST(KeyValue, KeepsInsertionOrderAndOverwrites) {
  KeyValueTable kv;
  kv.set("status", "ok").set("objective", 227.5).set("hops", 3).set("status", "infeasible");
  EXPECT_EQ(kv.text(), "key,value\r\nstatus,infeasible\r\nobjective,227.5\r\nhops,3\r\n");
}

TEST(Compare, NumbersWithinToleranceStringsExact) {
  const auto e = parse_csv("t_s,x_m,phase\n0,1000,rise\n1,2000,rise\n");
  const auto a = parse_csv("t_s,x_m,phase\n0,1000.00001,rise\n1,2000,turn\n");
  CompareOptions o;
  o.rtol = 1e-9;
  auto r = compare_csv(e, a, o);
  EXPECT_FALSE(r.equal);
  EXPECT_EQ(r.differences, 2u);  // 1e-8 relative > 1e-9, and the string
  EXPECT_EQ(r.report[0].column, "x_m");
  EXPECT_EQ(r.report[0].row_label, "t_s=0");
  EXPECT_EQ(r.report[1].column, "phase");
  o.rtol = 1e-6;
  r = compare_csv(e, a, o);
  EXPECT_EQ(r.differences, 1u);
  EXPECT_NE(r.summary().find("column phase: expected rise, actual turn"), std::string::npos);
}

TEST(Compare, AbsoluteToleranceAndNan) {
  const auto e = parse_csv("a,b\n0,nan\n");
  CompareOptions o;
  o.atol = 1e-3;
  EXPECT_TRUE(compare_csv(e, parse_csv("a,b\n0.0009,nan\n"), o).equal);
  EXPECT_FALSE(compare_csv(e, parse_csv("a,b\n0.0011,nan\n"), o).equal);
  EXPECT_FALSE(compare_csv(e, parse_csv("a,b\n0,1\n"), o).equal);
}

TEST(Compare, ShapeDifferencesAreReported) {
  const auto e = parse_csv("a,b\n1,2\n");
  auto r = compare_csv(e, parse_csv("a,c\n1,2\n"), {});
  EXPECT_FALSE(r.equal);
  EXPECT_NE(r.shape_error.find("columns differ"), std::string::npos);
  r = compare_csv(e, parse_csv("a,b\n1,2\n3,4\n"), {});
  EXPECT_FALSE(r.equal);
  EXPECT_NE(r.shape_error.find("row counts differ: expected 1, actual 2"), std::string::npos);
}

TEST(AtomicFile, WritesCompleteFileAndLeavesNoTemporary) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("trajopt_atomic_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  write_file_atomically(dir / "sub" / "summary.csv", "key,value\r\n");
  std::ifstream in(dir / "sub" / "summary.csv");
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_EQ(ss.str(), "key,value\r\n");
  int files = 0;
  for (const auto& entry : fs::directory_iterator(dir / "sub")) {
    (void)entry;
    ++files;
  }
  EXPECT_EQ(files, 1);
  fs::remove_all(dir);
}

TEST(AtomicFile, FailureNamesThePath) {
  try {
    write_file_atomically("/proc/trajopt_cannot_write_here/x.csv", "x");
    FAIL() << "expected an exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("trajopt_cannot_write_here"), std::string::npos);
  }
}

}  // namespace trajopt::output

#include "output/result_tables.hpp"

namespace trajopt::output {
TEST(ResultTables, TrajectoryColumnsAreTheSpecColumns) {
  // trajectory.csv columns, verbatim.
  const std::string spec =
      "t_s,x_m,y_m,z_m,vx_mps,vy_mps,vz_mps,mass_kg,altitude_m,latitude_deg,longitude_deg,"
      "ground_speed_mps,flight_path_angle_deg,heading_deg,mach,dynamic_pressure_pa,drag_n,"
      "thrust_n,phase\r\n";
  EXPECT_EQ(trajectory_table({}).text(), spec);
  TrajectoryRow r;
  r.phase = "vertical_rise";
  EXPECT_EQ(trajectory_table({r}).rows(), 1u);
}
TEST(ResultTables, OtherHeadersAreTheSpecColumns) {
  EXPECT_EQ(events_table({}).text(), "t_s,event,detail\r\n");
  EXPECT_EQ(parameters_table({}).text(), "name,value,lower,upper,unit,active\r\n");
  EXPECT_EQ(mbh_log_table({}).text(),
            "hop,chain,start_objective,local_objective,constraint_violation,feasible,improved,"
            "best_objective,local_evaluations,wall_s\r\n");
  EXPECT_EQ(cpu_times_table({}).text(),
            "integrator,order,tolerance,step_s,repeats,cpu_s_median,cpu_s_min,steps,"
            "rhs_evaluations,position_error_m,velocity_error_mps,mass_error_kg\r\n");
}
}  // namespace trajopt::output
