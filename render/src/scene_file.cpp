// SPDX-License-Identifier: MIT
// Scene file parser (docs/tools/render.md §Scene files). Each line is split
// into tokens (blanks and commas separate them); a '#' that starts a line or
// is followed by a blank starts a comment, so "#rrggbb" is a colour.
#include "signts/render/scene_file.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <glm/geometric.hpp>
#include <vector>

#include "signts/core/file.hpp"

namespace signts::render {
namespace {

using core::Error;
using core::ErrorCode;
using core::Location;

struct Token {
  std::string text;
  std::uint32_t column;  // 1-based
};

std::vector<Token> tokenize(std::string_view line, bool comments = true) {
  std::vector<Token> out;
  std::size_t i = 0;
  while (i < line.size()) {
    const char c = line[i];
    if (c == ' ' || c == '\t' || c == ',' || c == '\r') {
      ++i;
      continue;
    }
    const bool comment = comments && c == '#' &&
                         (out.empty() || i + 1 >= line.size() || line[i + 1] == ' ' || line[i + 1] == '\t');
    if (comment) break;
    const std::size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != ',' && line[i] != '\r') ++i;
    out.push_back({std::string(line.substr(start, i - start)), static_cast<std::uint32_t>(start + 1)});
  }
  return out;
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
  return s;
}

std::optional<float> to_float(std::string_view s) {
  float v = 0;
  const auto* end = s.data() + s.size();
  auto [p, ec] = std::from_chars(s.data(), end, v);
  if (ec != std::errc() || p != end || !std::isfinite(v)) return std::nullopt;
  return v;
}

/// Walks the tokens of one statement; errors point at the current token.
class Cursor {
 public:
  Cursor(const std::vector<Token>& t, std::uint32_t line) : t_(t), line_(line) {}
  bool done() const { return i_ >= t_.size(); }
  const std::string& peek() const { return t_[i_].text; }
  Error error(const std::string& what) const {
    const std::uint32_t col = done() ? (t_.empty() ? 1 : t_.back().column) : t_[i_].column;
    return Error(ErrorCode::Syntax, what, Location::at_line(line_, col));
  }
  core::Result<std::string> word(const char* what) {
    if (done()) return error(std::string("expected ") + what);
    return t_[i_++].text;
  }
  core::Result<float> number(const char* what) {
    if (done()) return error(std::string("expected ") + what);
    auto v = to_float(t_[i_].text);
    if (!v) return error(std::string("expected ") + what + ", got '" + t_[i_].text + "'");
    ++i_;
    return *v;
  }
  bool next_is_number() const { return !done() && to_float(t_[i_].text).has_value(); }
  core::Result<glm::vec3> vec3(const char* what) {
    glm::vec3 v(0);
    for (int k = 0; k < 3; ++k) {
      SIGNTS_ASSIGN_OR_RETURN(v[k], number(what));
    }
    return v;
  }
  core::Result<Colour> colour();

 private:
  const std::vector<Token>& t_;
  std::uint32_t line_;
  std::size_t i_ = 0;
};

core::Result<Colour> hex_colour(std::string_view s) {
  if (s.size() != 7 || s[0] != '#') return Error(ErrorCode::Syntax, "colour must be #rrggbb");
  unsigned v = 0;
  auto [p, ec] = std::from_chars(s.data() + 1, s.data() + 7, v, 16);
  if (ec != std::errc() || p != s.data() + 7) return Error(ErrorCode::Syntax, "colour must be #rrggbb");
  return Colour{static_cast<float>((v >> 16) & 0xFF) / 255.0f, static_cast<float>((v >> 8) & 0xFF) / 255.0f,
                static_cast<float>(v & 0xFF) / 255.0f, 1};
}

core::Result<Colour> Cursor::colour() {
  if (!done() && !peek().empty() && peek()[0] == '#') {
    auto c = hex_colour(peek());
    if (!c) return error(c.error().detail);
    ++i_;
    return c;
  }
  Colour c;
  SIGNTS_ASSIGN_OR_RETURN(c.r, number("colour (#rrggbb or r g b)"));
  SIGNTS_ASSIGN_OR_RETURN(c.g, number("green component"));
  SIGNTS_ASSIGN_OR_RETURN(c.b, number("blue component"));
  if (next_is_number()) {
    SIGNTS_ASSIGN_OR_RETURN(c.a, number("alpha"));
  }
  return c;
}

core::Result<void> camera_property(Cursor& cur, Camera& cam) {
  SIGNTS_ASSIGN_OR_RETURN(const std::string prop, cur.word("a camera property"));
  const std::string p = lower(prop);
  if (p == "location") {
    SIGNTS_ASSIGN_OR_RETURN(cam.location, cur.vec3("x y z"));
  } else if (p == "direction" || p == "face") {
    SIGNTS_ASSIGN_OR_RETURN(cam.direction, cur.vec3("x y z"));
  } else if (p == "up") {
    SIGNTS_ASSIGN_OR_RETURN(cam.up, cur.vec3("x y z"));
  } else if (p == "target") {
    SIGNTS_ASSIGN_OR_RETURN(const glm::vec3 t, cur.vec3("x y z"));
    cam.direction = t - cam.location;
  } else if (p == "fov") {
    SIGNTS_ASSIGN_OR_RETURN(cam.fov_deg, cur.number("degrees"));
  } else if (p == "aspect") {
    SIGNTS_ASSIGN_OR_RETURN(cam.aspect, cur.number("aspect ratio"));
  } else if (p == "near" || p == "nearz") {
    SIGNTS_ASSIGN_OR_RETURN(cam.near_z, cur.number("near distance"));
  } else if (p == "far" || p == "farz") {
    SIGNTS_ASSIGN_OR_RETURN(cam.far_z, cur.number("far distance"));
  } else {
    return Error(ErrorCode::Syntax, "unknown camera property '" + prop + "'");
  }
  return {};
}

core::Result<LightType> light_type(Cursor& cur) {
  SIGNTS_ASSIGN_OR_RETURN(const std::string w, cur.word("a light type"));
  const std::string t = lower(w);
  if (t == "directional" || t == "0" || t == "tvr_directional") return LightType::Directional;
  if (t == "positional" || t == "1" || t == "tvr_positional") return LightType::Positional;
  if (t == "spot" || t == "2" || t == "tvr_spot") return LightType::Spot;
  if (t == "global" || t == "3" || t == "tvr_global") return LightType::Global;
  return Error(ErrorCode::Syntax, "unknown light type '" + w + "' (directional, positional, spot, global)");
}

core::Result<void> light_property(Cursor& cur, Light& l) {
  SIGNTS_ASSIGN_OR_RETURN(const std::string prop, cur.word("a light property"));
  const std::string p = lower(prop);
  if (p == "type" || p == "lighttype") {
    SIGNTS_ASSIGN_OR_RETURN(l.type, light_type(cur));
  } else if (p == "ambient") {
    SIGNTS_ASSIGN_OR_RETURN(l.ambient, cur.colour());
  } else if (p == "diffuse") {
    SIGNTS_ASSIGN_OR_RETURN(l.diffuse, cur.colour());
  } else if (p == "specular") {
    SIGNTS_ASSIGN_OR_RETURN(l.specular, cur.colour());
  } else if (p == "direction") {
    SIGNTS_ASSIGN_OR_RETURN(l.direction, cur.vec3("x y z"));
  } else if (p == "position") {
    SIGNTS_ASSIGN_OR_RETURN(const glm::vec3 v, cur.vec3("x y z"));
    float w = 1;
    if (cur.next_is_number()) {
      SIGNTS_ASSIGN_OR_RETURN(w, cur.number("w"));
    }
    l.position = glm::vec4(v, w);
  } else if (p == "cutoff") {
    SIGNTS_ASSIGN_OR_RETURN(l.cutoff_deg, cur.number("degrees"));
  } else if (p == "exponent") {
    SIGNTS_ASSIGN_OR_RETURN(l.exponent, cur.number("exponent"));
  } else if (p == "attenuation") {
    SIGNTS_ASSIGN_OR_RETURN(const glm::vec3 a, cur.vec3("constant linear quadratic"));
    l.constant_attenuation = a.x;
    l.linear_attenuation = a.y;
    l.quadratic_attenuation = a.z;
  } else if (p == "constant" || p == "constattenuation") {
    SIGNTS_ASSIGN_OR_RETURN(l.constant_attenuation, cur.number("value"));
  } else if (p == "linear" || p == "linearattenuation") {
    SIGNTS_ASSIGN_OR_RETURN(l.linear_attenuation, cur.number("value"));
  } else if (p == "quadratic" || p == "quadraticattenuation") {
    SIGNTS_ASSIGN_OR_RETURN(l.quadratic_attenuation, cur.number("value"));
  } else {
    return Error(ErrorCode::Syntax, "unknown light property '" + prop + "'");
  }
  return {};
}

/// Runs `prop` until the statement ends, pointing errors at the property.
template <class Fn>
core::Result<void> each_property(Cursor& cur, Fn prop) {
  if (cur.done()) return cur.error("expected a property");
  while (!cur.done()) {
    const Error at = cur.error("");
    auto r = prop();
    if (!r) {
      Error e = r.error();
      if (e.where.empty()) e.where = at.where;
      return e;
    }
  }
  return {};
}

core::Result<void> light_statement(Cursor& cur, Scene& s) {
  SIGNTS_ASSIGN_OR_RETURN(const std::string name, cur.word("a light name"));
  if (!cur.done() && lower(cur.peek()) == "delete") {
    SIGNTS_ASSIGN_OR_RETURN(const std::string unused, cur.word("delete"));
    (void)unused;
    if (!cur.done()) return cur.error("nothing may follow 'delete'");
    if (!s.delete_light(name)) return cur.error("no light named '" + name + "'");
    return {};
  }
  Light& l = s.create_light(name);
  return each_property(cur, [&] { return light_property(cur, l); });
}

core::Result<void> statement(const std::vector<Token>& tokens, std::uint32_t line, Scene& s) {
  Cursor cur(tokens, line);
  SIGNTS_ASSIGN_OR_RETURN(const std::string kw, cur.word("a statement"));
  const std::string k = lower(kw);
  if (k == "camera") return each_property(cur, [&] { return camera_property(cur, s.camera); });
  if (k == "light") return light_statement(cur, s);
  if (k == "background" || k == "backcolor" || k == "global_light" || k == "globallight") {
    SIGNTS_ASSIGN_OR_RETURN(const Colour c, cur.colour());
    (k == "background" || k == "backcolor" ? s.background : s.global_light) = c;
  } else if (k == "lights") {
    SIGNTS_ASSIGN_OR_RETURN(const std::string w, cur.word("'clear'"));
    if (lower(w) != "clear")
      return Error(ErrorCode::Syntax, "expected 'lights clear'", Location::at_line(line, tokens[1].column));
    s.lights.clear();
  } else {
    return Error(ErrorCode::Syntax,
                 "unknown statement '" + kw + "' (camera, light, lights, background, global_light)",
                 Location::at_line(line, tokens[0].column));
  }
  if (!cur.done()) return cur.error("unexpected '" + cur.peek() + "'");
  return {};
}

// The shortest text that reads back as the same float: a printed scene, read
// again, is the same scene (%g kept 6 digits, so 1234.567 came back 1234.57).
std::string fmt(float v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}
std::string fmt(glm::vec3 v) { return fmt(v.x) + " " + fmt(v.y) + " " + fmt(v.z); }
std::string fmt(const Colour& c) {
  return fmt(c.r) + " " + fmt(c.g) + " " + fmt(c.b) + (c.a != 1 ? " " + fmt(c.a) : "");
}

}  // namespace

core::Result<void> apply_scene_text(std::string_view text, Scene& scene) {
  Scene s = scene;
  std::uint32_t line_no = 0;
  // A value out of range is only an error if the scene is still wrong at the
  // end (camera near 20000, then far 30000, is fine); it is then the line after
  // which the scene stayed wrong, the one that made it so.
  std::uint32_t blamed = 0;
  std::uint32_t blamed_column = 1;
  while (!text.empty() || line_no == 0) {
    const std::size_t nl = text.find('\n');
    const std::string_view line = text.substr(0, nl);
    text = nl == std::string_view::npos ? std::string_view{} : text.substr(nl + 1);
    ++line_no;
    const auto tokens = tokenize(line);
    if (tokens.empty()) continue;
    SIGNTS_RETURN_IF_ERROR(statement(tokens, line_no, s));
    if (s.validate().ok()) {
      blamed = 0;
    } else if (blamed == 0) {
      blamed = line_no;
      blamed_column = tokens[0].column;
    }
  }
  if (auto v = s.validate(); !v) {
    if (blamed == 0) return v.error();  // the scene given was wrong before the text
    return Error(v.error().code, v.error().message(), Location::at_line(blamed, blamed_column));
  }
  scene = std::move(s);
  return {};
}

core::Result<void> apply_scene_statement(std::string_view text, Scene& scene) {
  return apply_scene_text(text, scene);
}

core::Result<void> apply_scene_file(const std::string& path, Scene& scene) {
  auto text = core::read_text_file(path);
  if (!text) return text.error();
  auto r = apply_scene_text(*text, scene);
  if (!r) return r.error().in_file(path);
  return {};
}

std::string format_scene(const Scene& s) {
  const Camera& c = s.camera;
  std::string out = "# signts render scene (docs/tools/render.md)\n";
  out += "background " + fmt(s.background) + "\nglobal_light " + fmt(s.global_light) + "\n";
  out += "camera location " + fmt(c.location) + " direction " + fmt(c.direction) + " up " + fmt(c.up) + "\n";
  out += "camera fov " + fmt(c.fov_deg) + " aspect " + fmt(c.aspect) + " near " + fmt(c.near_z) + " far " +
         fmt(c.far_z) + "\nlights clear\n";
  for (const Light& l : s.lights) {
    const std::string p = "light " + l.name + " ";
    out += p + "type " + std::string(to_string(l.type)) + "\n";
    out += p + "ambient " + fmt(l.ambient) + " diffuse " + fmt(l.diffuse) + " specular " + fmt(l.specular) +
           "\n";
    out += p + "position " + fmt(glm::vec3(l.position)) + " " + fmt(l.position.w) + " direction " +
           fmt(l.direction) + "\n";
    out += p + "cutoff " + fmt(l.cutoff_deg) + " exponent " + fmt(l.exponent) + " attenuation " +
           fmt(l.constant_attenuation) + " " + fmt(l.linear_attenuation) + " " +
           fmt(l.quadratic_attenuation) + "\n";
  }
  return out;
}

core::Result<Colour> parse_colour(std::string_view text) {
  const auto tokens = tokenize(text, false);
  if (tokens.size() == 1 && tokens[0].text[0] == '#') return hex_colour(tokens[0].text);
  if (tokens.size() < 3 || tokens.size() > 4)
    return Error(ErrorCode::Syntax, "colour must be #rrggbb or r,g,b");
  Cursor cur(tokens, 1);
  auto c = cur.colour();
  if (!c) return Error(ErrorCode::Syntax, "colour must be #rrggbb or r,g,b with numbers in [0, 1]");
  if (!(c->r >= 0 && c->r <= 1 && c->g >= 0 && c->g <= 1 && c->b >= 0 && c->b <= 1 && c->a >= 0 && c->a <= 1))
    return Error(ErrorCode::InvalidArgument, "colour components must be in [0, 1]");
  return c;
}

core::Result<glm::vec3> parse_vec3(std::string_view text) {
  const auto tokens = tokenize(text, false);
  Cursor cur(tokens, 1);
  auto v = cur.vec3("x,y,z");
  if (!v || tokens.size() != 3) return Error(ErrorCode::Syntax, "expected three numbers x,y,z");
  return v;
}

}  // namespace signts::render
