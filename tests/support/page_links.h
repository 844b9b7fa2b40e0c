#pragma once
// The offline check of a generated page (issue 13): every src and href of DIR/index.html must be
// a relative file of DIR that exists and is not empty, and the page runs no script.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace lbmtrace::test {

namespace fs = std::filesystem;

/// The src and href targets of `dir`/index.html that are not a relative, existing, non-empty
/// file of `dir` (a scheme, an absolute path, "..", a missing file), and how many it has.
inline std::vector<std::string> unresolved_links(const fs::path& dir, int* count) {
    std::ifstream in(dir / "index.html");
    std::stringstream text;
    text << in.rdbuf();
    const std::string html = text.str();
    std::vector<std::string> bad;
    *count = 0;
    const std::regex attribute(R"re((src|href)\s*=\s*"([^"]*)")re");
    for (auto it = std::sregex_iterator(html.begin(), html.end(), attribute);
         it != std::sregex_iterator(); ++it) {
        ++*count;
        const std::string target = (*it)[2];
        const bool relative = target.find(':') == std::string::npos && !target.empty() &&
                              target[0] != '/' && target.find("..") == std::string::npos;
        std::error_code ec;
        if (!relative || !fs::is_regular_file(dir / target) || fs::file_size(dir / target, ec) == 0)
            bad.push_back(target);
    }
    if (html.find("<script") != std::string::npos) bad.push_back("<script>");
    return bad;
}

inline void expect_page_resolves(const fs::path& dir, int at_least) {
    ASSERT_TRUE(fs::exists(dir / "index.html"));
    int count = 0;
    const std::vector<std::string> bad = unresolved_links(dir, &count);
    std::printf("%s/index.html: %d links and images, %zu unresolved (bound 0)\n",
                dir.string().c_str(), count, bad.size());
    for (const std::string& b : bad) ADD_FAILURE() << "unresolved: " << b;
    EXPECT_GE(count, at_least);
}

}  // namespace lbmtrace::test
