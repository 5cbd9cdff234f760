#include "data/label_captions.h"

#include <algorithm>
#include <cctype>
#include <map>
#include <set>

namespace phasefusion::data {
namespace {

struct ContentPhrase {
    std::string verb_phrase;  // third person: "walks and turns left"
    std::string alternative;  // a second wording
};

// Contents of Bandai Namco datasets 1 and 2.
const std::map<std::string, ContentPhrase>& content_phrases() {
    static const std::map<std::string, ContentPhrase> m = {
        {"walk", {"walks forward", "walks straight ahead"}},
        {"walk-back", {"walks backward", "steps backwards"}},
        {"walk-left", {"walks to the left", "walks sideways to the left"}},
        {"walk-right", {"walks to the right", "walks sideways to the right"}},
        {"walk-turn-left", {"walks and turns left", "walks forward and then turns left"}},
        {"walk-turn-right", {"walks and turns right", "walks forward and then turns right"}},
        {"run", {"runs forward", "jogs straight ahead"}},
        {"dash", {"dashes forward", "sprints ahead"}},
        {"bow", {"bows", "bends forward in a bow"}},
        {"bye", {"waves goodbye", "waves a hand to say goodbye"}},
        {"byebye", {"waves goodbye with both hands", "waves both hands to say goodbye"}},
        {"call", {"calls someone over", "beckons someone to come closer"}},
        {"dance-short", {"dances briefly", "does a short dance"}},
        {"dance-long", {"dances", "does a long dance"}},
        {"guide", {"guides someone with an arm", "points the way with a hand"}},
        {"kick", {"kicks", "kicks with one leg"}},
        {"punch", {"punches", "throws a punch"}},
        {"respond", {"responds with a gesture", "answers with a hand gesture"}},
        {"slash", {"slashes with a sword", "swings a sword"}},
        {"wave-both-hands", {"waves both hands", "waves with both arms"}},
        {"wave-left-hand", {"waves the left hand", "waves with the left arm"}},
        {"wave-right-hand", {"waves the right hand", "waves with the right arm"}},
        {"raise-up-both-hands", {"raises both hands", "lifts both arms up"}},
        {"raise-up-left-hand", {"raises the left hand", "lifts the left arm up"}},
        {"raise-up-right-hand", {"raises the right hand", "lifts the right arm up"}},
    };
    return m;
}

struct StylePhrase {
    std::string adjective;  // "a/an <adjective> person"
    std::string manner;     // appended to the verb phrase
};

const std::map<std::string, StylePhrase>& style_phrases() {
    static const std::map<std::string, StylePhrase> m = {
        {"happy", {"happy", "happily"}},
        {"sad", {"sad", "sadly"}},
        {"angry", {"angry", "angrily"}},
        {"proud", {"proud", "proudly"}},
        {"not-confident", {"timid", "without confidence"}},
        {"musical", {"theatrical", "like in a musical"}},
        {"giant", {"giant", "like a giant"}},
        {"chimpira", {"thuggish", "like a thug"}},
        {"active", {"energetic", "energetically"}},
        {"elderly", {"elderly", "like an elderly person"}},
        {"old", {"old", "like an old person"}},
        {"exhausted", {"exhausted", "wearily"}},
        {"tired", {"tired", "tiredly"}},
        {"feminine", {"feminine", "in a feminine way"}},
        {"masculine", {"masculine", "in a masculine way"}},
        {"masculinity", {"masculine", "in a masculine way"}},
        {"youthful", {"youthful", "in a youthful way"}},
        {"childish", {"childish", "like a child"}},
    };
    return m;
}

// Base form -> third person for the verbs that open motion descriptions.
const std::set<std::string>& verb_lexicon() {
    static const std::set<std::string> s = {
        "walk",    "run",   "jog",   "jump",   "hop",    "climb",   "sit",     "stand", "dangle", "rock",
        "lower",   "raise", "lift",  "punch",  "kick",   "dance",   "dribble", "wave",  "turn",   "spin",
        "bow",     "throw", "catch", "swing",  "step",   "balance", "stretch", "bend",  "squat",  "kneel",
        "crawl",   "roll",  "shoot", "reach",  "pick",   "put",     "push",    "pull",  "carry",  "box",
        "strike",  "slash", "dash",  "sprint", "stroll", "march",   "skip",    "lean",  "rotate", "shuffle",
        "stumble", "stop",  "look",  "point",  "call",   "guide",   "respond", "move",  "play"};
    return s;
}

std::string third_person(const std::string& verb) {
    if (verb.empty()) return verb;
    auto ends = [&](const char* s) {
        std::string x(s);
        return verb.size() >= x.size() && verb.compare(verb.size() - x.size(), x.size(), x) == 0;
    };
    if (ends("s") || ends("sh") || ends("ch") || ends("x") || ends("z") || ends("o")) return verb + "es";
    if (ends("y") && verb.size() > 1 && std::string("aeiou").find(verb[verb.size() - 2]) == std::string::npos)
        return verb.substr(0, verb.size() - 1) + "ies";
    return verb + "s";
}

std::string article_for(const std::string& word) {
    return !word.empty() && std::string("aeiou").find(word[0]) != std::string::npos ? "an" : "a";
}

std::string clean(std::string s) {
    for (char& c : s) {
        if (c == '#' || c == '\t' || c == '\n' || c == '\r') c = ' ';
        c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    }
    std::string out;
    for (char c : s)
        if (!(c == ' ' && (out.empty() || out.back() == ' '))) out += c;
    while (!out.empty() && out.back() == ' ') out.pop_back();
    return out;
}

// "run/jog" -> "runs or jogs"; "climb, sit, dangle legs" -> "climbs, sits, dangles legs".
std::string describe_as_verb_phrase(const std::string& description) {
    std::string out, word;
    bool at_phrase_start = true;
    auto flush           = [&]() {
        if (word.empty()) return;
        out += at_phrase_start && verb_lexicon().count(word) ? third_person(word) : word;
        at_phrase_start = false;
        word.clear();
    };
    for (char c : description) {
        if (std::isalpha(static_cast<unsigned char>(c)) || c == '\'') {
            word += c;
            continue;
        }
        flush();
        if (c == '/') {
            out += " or ";
            at_phrase_start = true;
        } else if (c == ',' || c == '-' || c == ';' || c == '(' || c == ':') {
            out += c == '-' ? "," : std::string(1, c);
            at_phrase_start = true;
        } else {
            out += c;
        }
    }
    flush();
    return clean(out);
}

Caption make_caption(const std::string& text) {
    Caption c;
    c.text   = clean(text);
    c.tokens = tag_tokens(c.text);
    return c;
}

}  // namespace

std::vector<std::string> tag_tokens(const std::string& caption) {
    static const std::set<std::string> det   = {"a",     "an",  "the",  "his",  "her",
                                                "their", "its", "some", "this", "that"};
    static const std::set<std::string> pron  = {"someone", "he",        "she",  "it",
                                                "they",    "something", "them", "him"};
    static const std::set<std::string> adp   = {"to",     "with",   "in",      "on",   "at",      "like",
                                                "of",     "over",   "by",      "from", "without", "into",
                                                "around", "across", "through", "up",   "down"};
    static const std::set<std::string> cconj = {"and", "or", "but"};
    static const std::set<std::string> adv = {"forward",  "backward", "backwards", "then", "briefly", "ahead",
                                              "sideways", "straight", "away",      "back", "closer"};
    static const std::set<std::string> adj = {
        "left",      "right",      "both",     "short",    "long",      "one",      "happy",
        "sad",       "angry",      "proud",    "timid",    "elderly",   "old",      "exhausted",
        "tired",     "giant",      "normal",   "feminine", "masculine", "youthful", "childish",
        "energetic", "theatrical", "thuggish", "slow",     "fast"};
    std::vector<std::string> out;
    std::string word;
    auto flush = [&]() {
        if (word.empty()) return;
        std::string w = word, lemma = word, pos = "NOUN";
        word.clear();
        if (det.count(w))
            pos = "DET";
        else if (pron.count(w))
            pos = "PRON";
        else if (adp.count(w))
            pos = "ADP";
        else if (cconj.count(w))
            pos = "CCONJ";
        else if (adv.count(w) || (w.size() > 3 && w.ends_with("ly")))
            pos = "ADV";
        else if (adj.count(w))
            pos = "ADJ";
        else if (std::all_of(w.begin(), w.end(), [](unsigned char c) { return std::isdigit(c); }))
            pos = "NUM";
        else {
            for (const auto& v : verb_lexicon()) {
                std::string stem = v.ends_with("e") ? v.substr(0, v.size() - 1) : v;
                if (w == v || w == third_person(v) || w == stem + "ing" || w == v + v.back() + "ing") {
                    lemma = v;
                    pos   = "VERB";
                    break;
                }
            }
        }
        out.push_back(lemma + "/" + pos);
    };
    for (char c : caption) {
        if (std::isalnum(static_cast<unsigned char>(c)) || c == '\'') {
            word += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
        } else {
            flush();
        }
    }
    flush();
    return out;
}

std::vector<Caption> captions_for_labels(const ClipLabels& labels) {
    std::vector<Caption> out;
    if (!labels.description.empty()) {
        // CMU style "playground - climb, sit": the part before " - " is the setting.
        std::string d = clean(labels.description), setting;
        if (size_t dash = d.find(" - "); dash != std::string::npos) {
            setting = d.substr(0, dash);
            d       = d.substr(dash + 3);
        }
        std::string first = d.substr(0, d.find_first_of(" ,/"));
        std::string vp    = verb_lexicon().count(first) ? describe_as_verb_phrase(d) : "does " + d;
        std::string where = setting.empty() ? "" : " (" + setting + ")";
        out.push_back(make_caption("a person " + vp + where));
        out.push_back(make_caption("someone " + vp + where));
        out.push_back(make_caption(setting.empty() ? d : setting + ": " + d));
        return out;
    }
    std::string content = clean(labels.content);
    ContentPhrase phrase;
    if (auto it = content_phrases().find(content); it != content_phrases().end()) {
        phrase = it->second;
    } else {
        std::string words = content;
        std::replace(words.begin(), words.end(), '-', ' ');
        std::string first  = words.substr(0, words.find(' '));
        phrase.verb_phrase = verb_lexicon().count(first) ? describe_as_verb_phrase(words)
                                                         : "does " + article_for(words) + " " + words;
        phrase.alternative = phrase.verb_phrase;
    }
    std::string style = clean(labels.style);
    if (style.empty() || style == "normal" || style == "neutral") {
        out.push_back(make_caption("a person " + phrase.verb_phrase));
        out.push_back(make_caption("someone " + phrase.alternative));
        out.push_back(make_caption("a person " + phrase.alternative + " in a normal way"));
        return out;
    }
    StylePhrase sp;
    if (auto it = style_phrases().find(style); it != style_phrases().end()) {
        sp = it->second;
    } else {
        std::string words = style;
        std::replace(words.begin(), words.end(), '-', ' ');
        sp = {words, "in a " + words + " way"};
    }
    out.push_back(
        make_caption(article_for(sp.adjective) + " " + sp.adjective + " person " + phrase.verb_phrase));
    out.push_back(make_caption("a person " + phrase.verb_phrase + " " + sp.manner));
    out.push_back(make_caption("someone " + phrase.alternative + ", moving " + sp.manner));
    return out;
}

}  // namespace phasefusion::data
