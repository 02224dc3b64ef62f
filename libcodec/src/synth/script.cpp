// Motion script parsing and layout.
#include "script.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "rng.h"

namespace t3dv::synth {
namespace {

// The built-in script: 30 s, 12 actions (walk and stand revisited), holds, cyclic actions,
// and poses of different topology (hands on hips: genus 2; hands joined: genus 1; ball: two
// components while it flies).
const char* const kDefaultScript = R"(# t3dv synth built-in motion script
# action seconds [speed=X] [amplitude=X] [blend=S]
stand 2.0
raise_arms 2.0
wave 2.5
walk 3.0
hands_on_hips 2.5
squat 2.5
ball 3.5
bow 2.0
kick 2.5
turn 2.0
hands_joined 2.0
walk 2.5
stand 1.0
)";

std::string known_actions() {
  std::string s;
  for (const std::string& n : action_names()) {
    if (!s.empty()) s += ", ";
    s += n;
  }
  return s;
}

bool parse_double(const std::string& s, double& out) {
  if (s.empty()) return false;
  std::istringstream is(s);
  is.imbue(std::locale::classic());
  is >> out;
  return !is.fail() && is.eof() && std::isfinite(out);
}

}  // namespace

const std::string& default_script_text() {
  static const std::string text = kDefaultScript;
  return text;
}

Result<std::vector<ScriptEntry>> parse_script(const std::string& text, const std::string& name) {
  std::vector<ScriptEntry> out;
  std::istringstream in(text);
  std::string line;
  std::uint64_t line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (const auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
    std::istringstream words(line);
    std::string action, seconds, kv;
    if (!(words >> action)) continue;
    auto fail = [&](const std::string& what) {
      return Result<std::vector<ScriptEntry>>(parse_error(at_line(name, line_no, what)));
    };
    const auto a = action_by_name(action);
    if (!a) return fail("unknown action '" + action + "' (known: " + known_actions() + ")");
    ScriptEntry e;
    e.action = *a;
    if (!(words >> seconds)) return fail("missing duration after '" + action + "'");
    if (!parse_double(seconds, e.seconds) || !(e.seconds > 0) || e.seconds > 3600) {
      return fail("duration '" + seconds + "' is not a number of seconds in (0, 3600]");
    }
    while (words >> kv) {
      const auto eq = kv.find('=');
      const std::string key = kv.substr(0, eq);
      double v = 0;
      if (eq == std::string::npos || !parse_double(kv.substr(eq + 1), v)) {
        return fail("expected key=number, got '" + kv + "'");
      }
      if (key == "speed") {
        if (v < 0.1 || v > 10) return fail("speed must be in [0.1, 10]");
        e.params.speed = v;
      } else if (key == "amplitude") {
        if (v < 0 || v > 1.5) return fail("amplitude must be in [0, 1.5]");
        e.params.amplitude = v;
      } else if (key == "blend") {
        if (v < 0 || v > 2) return fail("blend must be in [0, 2] seconds");
        e.params.blend = v;
      } else {
        return fail("unknown key '" + key + "' (known: speed, amplitude, blend)");
      }
    }
    out.push_back(e);
  }
  if (out.empty()) return parse_error(name + ": the script has no actions");
  return out;
}

std::vector<ScriptEntry> shuffle_script(std::vector<ScriptEntry> script, std::uint64_t seed) {
  if (seed == 1) return script;
  Rng rng(seed);
  for (std::size_t i = script.size(); i > 1; --i) {
    std::swap(script[i - 1], script[std::size_t(rng.below(i))]);
  }
  for (ScriptEntry& e : script) e.seconds *= rng.uniform(0.7, 1.3);
  return script;
}

std::vector<TimedSegment> layout_script(const std::vector<ScriptEntry>& script,
                                        std::uint32_t frames, double fps) {
  std::vector<TimedSegment> out;
  double t = 0, yaw = 0;
  std::uint32_t next_first = 0;
  for (std::size_t k = 0; next_first < frames; ++k) {
    const ScriptEntry& e = script[k % script.size()];
    t += e.seconds;
    const double end_frame = std::round(t * fps);
    std::uint32_t last = end_frame < 1 ? 0u : std::uint32_t(std::min<double>(end_frame, 4.0e9)) - 1;
    last = std::max(last, next_first);  // at least one frame
    last = std::min(last, frames - 1);
    TimedSegment s;
    s.entry = e;
    s.entry.params.clock = next_first / fps;
    s.first = next_first;
    s.last = last;
    s.start = next_first / fps;
    s.duration = (last + 1 - next_first) / fps;
    s.yaw0 = yaw;
    yaw += action_total_yaw(e.action, e.params, s.duration);
    yaw = std::remainder(yaw, 2 * 3.14159265358979323846);
    out.push_back(s);
    next_first = last + 1;
  }
  return out;
}

}  // namespace t3dv::synth
