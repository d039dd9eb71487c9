// The piece report: every section present, steps not run marked so, the
// page self-contained and clean in a real headless browser.
#include "anamorph/piece/report.h"

#include <gtest/gtest.h>

#include <fstream>
#include <regex>

#include "anamorph/piece/sculpt_step.h"
#include "headless_chromium.h"
#include "piece_fixture.h"

namespace anamorph::piece {
namespace {

namespace fs = std::filesystem;

TEST(PieceReport, LoadsInHeadlessChromiumWithEverySection) {
  const PieceLayout piece = testing::PieceWithDomeMirror("report");
  optics::SculptOptions sculpt;
  sculpt.quiet = true;
  sculpt.width = sculpt.height = 128;
  RunSculptStep(piece, sculpt);
  const fs::path html = WritePieceReport(piece);
  ASSERT_TRUE(fs::exists(html));
  ASSERT_TRUE(fs::exists(piece.report() / "report.json"));
  std::ifstream in(html);
  const std::string page((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // Self-contained: no link to anything outside the page.
  EXPECT_EQ(page.find("src=\"http"), std::string::npos);
  EXPECT_EQ(page.find("href=\"http"), std::string::npos);
  EXPECT_EQ(page.find("src=\"file"), std::string::npos);

  const testing::BrowserResult browser = testing::LoadInChromium(html);
  ASSERT_EQ(browser.exit_code, 0) << browser.console;
  EXPECT_TRUE(browser.console.empty()) << browser.console;
  for (const char* id : {"status", "press", "scan", "deflect", "views", "installation", "zone", "optimize", "fab", "warnings"}) {
    EXPECT_NE(browser.dom.find(std::string("<section id=\"") + id + "\""), std::string::npos) << id;
  }
  // The sculpt images (intended, artifacts, side view) decoded in the browser.
  std::smatch m;
  ASSERT_TRUE(std::regex_search(browser.dom, m, std::regex("data-images=\"(\\d+)/(\\d+)\""))) << "the load script did not run";
  EXPECT_EQ(m[1], m[2]);
  EXPECT_GE(std::stoi(m[2]), 3);
  EXPECT_NE(browser.dom.find("This step has not run yet."), std::string::npos);  // press, scan, deflect, optimize, fab
  // The viewing zone: the sweet spot's size and place, and the heat map.
  EXPECT_NE(browser.dom.find("sweet spot on the floor (mm, width × depth)"), std::string::npos);
  EXPECT_FALSE(std::regex_search(browser.dom, std::regex("&amp;[a-z]+[0-9]*;"))) << "an HTML entity escaped twice";
  EXPECT_NE(browser.dom.find("alt=\"sculpt/viewing_zone.png\""), std::string::npos);
}

}  // namespace
}  // namespace anamorph::piece
