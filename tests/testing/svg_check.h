// An SVG document parsed with expat for tests: elements by class (with their
// attributes), the root's name and all character data. Header-only; the test
// that includes it links EXPAT::EXPAT. Not thread-safe (one parse per call).
#ifndef DPNAV_TESTS_TESTING_SVG_CHECK_H_
#define DPNAV_TESTS_TESTING_SVG_CHECK_H_

#include <expat.h>

#include <map>
#include <memory>
#include <string>
#include <vector>

namespace dpnav::testing {

struct ParsedSvg {
  bool ok = false;
  std::string error;  // Expat's message when !ok.
  std::string root;   // The root element's name.
  std::map<std::string, std::vector<std::map<std::string, std::string>>> by_class;
  std::string text;  // All character data, in order.
  size_t Count(const std::string& cls) const {
    auto it = by_class.find(cls);
    return it == by_class.end() ? 0 : it->second.size();
  }
};

inline ParsedSvg ParseSvgText(const std::string& xml) {
  ParsedSvg svg;
  std::unique_ptr<XML_ParserStruct, void (*)(XML_Parser)> parser(XML_ParserCreate("UTF-8"),
                                                                 XML_ParserFree);
  XML_SetUserData(parser.get(), &svg);
  XML_SetStartElementHandler(parser.get(),
                             [](void* data, const XML_Char* name, const XML_Char** atts) {
                               auto* s = static_cast<ParsedSvg*>(data);
                               if (s->root.empty()) s->root = name;
                               std::map<std::string, std::string> attrs;
                               for (int k = 0; atts[k] != nullptr; k += 2)
                                 attrs[atts[k]] = atts[k + 1];
                               if (attrs.count("class"))
                                 s->by_class[attrs["class"]].push_back(attrs);
                             });
  XML_SetCharacterDataHandler(parser.get(), [](void* data, const XML_Char* s, int len) {
    static_cast<ParsedSvg*>(data)->text.append(s, static_cast<size_t>(len));
  });
  if (XML_Parse(parser.get(), xml.data(), static_cast<int>(xml.size()), XML_TRUE) ==
      XML_STATUS_ERROR) {
    svg.error = XML_ErrorString(XML_GetErrorCode(parser.get()));
    return svg;
  }
  svg.ok = true;
  return svg;
}

}  // namespace dpnav::testing

#endif  // DPNAV_TESTS_TESTING_SVG_CHECK_H_
