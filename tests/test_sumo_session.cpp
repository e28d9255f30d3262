// The SUMO adapter's session: libsumo starts in process, libtraci runs `sumo` as a
// child process, on a network built by netconvert; both step, report their
// version, and close.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "sumo/sumo_session.hpp"

namespace afada::sumo {
namespace {

namespace fs = std::filesystem;

fs::path tiny_network() {
  const fs::path dir = fs::temp_directory_path() / ("afada-sumo-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "n.nod.xml") << "<nodes><node id=\"a\" x=\"0\" y=\"0\" type=\"unregulated\"/>"
                                      "<node id=\"b\" x=\"8\" y=\"0\" type=\"unregulated\"/></nodes>\n";
  std::ofstream(dir / "n.edg.xml") << "<edges><edge id=\"ab\" from=\"a\" to=\"b\" numLanes=\"1\"/></edges>\n";
  const std::string cmd = "netconvert --no-warnings -n " + (dir / "n.nod.xml").string() + " -e " +
                          (dir / "n.edg.xml").string() + " -o " + (dir / "n.net.xml").string() +
                          " --no-internal-links > /dev/null 2>&1";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << "netconvert failed";
  return dir;
}

TEST(SumoSession, StartsStepsAndCloses) {
  const fs::path dir = tiny_network();
  {
    SumoSession s({"-n", (dir / "n.net.xml").string(), "--end", "20"});
    EXPECT_NE(s.version().find("SUMO"), std::string::npos) << s.version();
    for (int i = 0; i < 10; ++i) s.step();
    EXPECT_DOUBLE_EQ(s.time_s(), 10.0);
    EXPECT_THROW(SumoSession({"-n", "x"}), std::logic_error);  // one per process
  }
  EXPECT_THROW(SumoSession({"-n", (dir / "missing.net.xml").string()}), std::runtime_error);
  fs::remove_all(dir);
}

TEST(SumoSession, TraciRunsSumoAsAChildProcess) {
  const fs::path dir = tiny_network();
  const SessionOptions traci{Client::Traci, "sumo", {}, {}};
  {
    SumoSession s({"-n", (dir / "n.net.xml").string(), "--end", "20"}, traci);
    EXPECT_NE(s.version().find("libtraci"), std::string::npos) << s.version();
    for (int i = 0; i < 10; ++i) s.step();
    EXPECT_DOUBLE_EQ(s.time_s(), 10.0);
  }
  // A program that is not there, and a SUMO that refuses its network, are errors.
  EXPECT_THROW(SumoSession({"-n", "x"}, SessionOptions{Client::Traci, "no-such-sumo", {}, {}}), std::runtime_error);
  EXPECT_THROW(SumoSession({"-n", (dir / "missing.net.xml").string()}, traci), std::runtime_error);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace afada::sumo
