// ftfy, html.unescape, str.lower and the pre-tokenizer, one behaviour at a time. Expected values
// are the outputs of the Python functions (examples from ftfy's and CPython's documentation).
#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

#include "text/clip_text_clean.h"
#include "text/ftfy_fix.h"
#include "text/html_unescape.h"
#include "text/mojibake.h"
#include "text/unicode_text.h"

namespace phasefusion::text {
namespace {

std::u32string u32(std::string_view utf8) {
    return decode_utf8_lossy(utf8);
}
std::string fix(std::string_view utf8) {
    return encode_utf8(ftfy_fix_text(u32(utf8)));
}
std::string fix_enc(std::string_view utf8) {
    return encode_utf8(fix_encoding(u32(utf8)));
}

TEST(Utf8, LossyDecodingGivesOneReplacementPerBadByte) {
    EXPECT_EQ(decode_utf8_lossy("a\xff"), U"a\uFFFD");
    EXPECT_EQ(decode_utf8_lossy("\xe2\x82"
                                "A"),
              U"\uFFFD\uFFFDA");
    EXPECT_EQ(decode_utf8_lossy("\xed\xa0\x80"), U"\uFFFD\uFFFD\uFFFD");  // a surrogate
    EXPECT_EQ(decode_utf8_lossy("\xc0\x80"), U"\uFFFD\uFFFD");            // overlong
    EXPECT_EQ(decode_utf8_lossy("\xf0\x9f\x91\x8d"), U"\U0001F44D");
    EXPECT_FALSE(decode_utf8_strict("\xf4\x90\x80\x80").has_value());
    EXPECT_EQ(encode_utf8(U"caf\u00E9 \U0001F44D"), "caf\xc3\xa9 \xf0\x9f\x91\x8d");
}

TEST(PythonStr, LowerUsesFullMappingsAndFinalSigma) {
    EXPECT_EQ(python_lower(U"\u0130stanbul"), U"i\u0307stanbul");
    EXPECT_EQ(python_lower(U"\u039F\u0394\u039F\u03A3 \u03A3\u0391"),
              U"\u03BF\u03B4\u03BF\u03C2 \u03C3\u03B1");
    EXPECT_EQ(python_lower(U"STRASSE \u1E9E"), U"strasse \u00DF");
    EXPECT_EQ(python_strip(U"\u00A0\u3000 x \u001F\u0085"), U"x");
}

TEST(HtmlUnescape, PythonSemantics) {
    EXPECT_EQ(python_html_unescape(U"&lt;3 &amp; &quot;"), U"<3 & \"");
    EXPECT_EQ(python_html_unescape(U"&amp"), U"&");             // legacy name without ';'
    EXPECT_EQ(python_html_unescape(U"&notit;"), U"\u00ACit;");  // longest known prefix
    EXPECT_EQ(python_html_unescape(U"&#128;&#x27;&#39"), U"\u20AC''");
    EXPECT_EQ(python_html_unescape(U"&#x110000;&#0;"), U"\uFFFD\uFFFD");
    EXPECT_EQ(python_html_unescape(U"a&#1;b&#xD800;"), U"ab\uFFFD");
    EXPECT_EQ(python_html_unescape(U"&#; &# &nosuch; &"), U"&#; &# &nosuch; &");
    EXPECT_EQ(python_html_unescape(U"&amp;amp;"), U"&amp;");  // one level at a time
}

TEST(HtmlUnescape, FtfyOnlyTakesCompleteReferences) {
    EXPECT_EQ(ftfy_unescape_html(U"&lt;tag&gt;"), U"<tag>");
    EXPECT_EQ(ftfy_unescape_html(U"P&eacute;rez P&EACUTE;REZ"), U"P\u00E9rez P\u00C9REZ");
    EXPECT_EQ(ftfy_unescape_html(U"BUNDESSTRA&SZLIG;E"), U"BUNDESSTRASSE");
    EXPECT_EQ(ftfy_unescape_html(U"&ntilde; &Ntilde; &NTILDE; &nTILDE;"), U"\u00F1 \u00D1 \u00D1 &nTILDE;");
    EXPECT_EQ(ftfy_unescape_html(U"this&not that &amp"), U"this&not that &amp");
    EXPECT_EQ(ftfy_unescape_html(U"&#x2019;&#12x;"), U"\u2019&#12x;");
}

TEST(Ftfy, FixesMojibake) {
    EXPECT_EQ(fix_enc("s\xc3\x83\xc2\xb3"), "s\xc3\xb3");                             // sÃ³ -> só
    EXPECT_EQ(fix_enc("voil\xc3\x83 le travail"), "voil\xc3\xa0 le travail");         // restore_byte_a0
    EXPECT_EQ(fix_enc("\xc3\x83\xc2\xbanico"), "\xc3\xbanico");                       // Ãºnico
    EXPECT_EQ(fix_enc("This \xc3\xa2\xe2\x82\xac\xe2\x80\x9d should be an em dash"),  // â€”
              "This \xe2\x80\x94 should be an em dash");
    EXPECT_EQ(fix_enc("sch\xc3\x83\xc2\xb6n"), "sch\xc3\xb6n");
    // Two layers: 'ಠ_ಠ' encoded twice.
    EXPECT_EQ(fix_enc("\xc3\x83\xc2\xa0\xc3\x82\xc2\xb2\xc3\x82\xc2\xa0_"
                      "\xc3\x83\xc2\xa0\xc3\x82\xc2\xb2\xc3\x82\xc2\xa0"),
              "\xe0\xb2\xa0_\xe0\xb2\xa0");
    // Latin-1 that was Windows-1252: a C1 control becomes the ellipsis.
    EXPECT_EQ(fix_enc("This text was never UTF-8 at all\xc2\x85"),
              "This text was never UTF-8 at all\xe2\x80\xa6");
    // A lost byte (U+FFFD where 9D was) still decodes the rest.
    EXPECT_EQ(fix_enc("\xc3\xa2\xe2\x82\xac\xc5\x93 like this \xc3\xa2\xe2\x82\xac\xef\xbf\xbd"),
              "\xe2\x80\x9c like this \xef\xbf\xbd");
}

TEST(Ftfy, LeavesGoodTextAlone) {
    for (const char* good :
         {"This text is fine already :\xc3\xbe",
          "not such a fan of Charlotte Bront\xc3\xab\xe2\x80\xa6\xe2\x80\x9d",
          "AH\xc3\x85\xe2\x84\xa2, the new sofa from IKEA\xc2\xae", "caf\xc3\xa9 na\xc3\xafve",
          "\xe4\xb8\x80\xe4\xb8\xaa\xe4\xba\xba", "\xd1\x87\xd0\xb5\xd0\xbb\xd0\xbe\xd0\xb2\xd0\xb5\xd0\xba"})
        EXPECT_EQ(fix_enc(good), good);
}

TEST(Ftfy, FixText) {
    EXPECT_EQ(fix("\xc3\xa2\xc5\x93\xe2\x80\x9d No problems"), "\xe2\x9c\x94 No problems");  // âœ” -> ✔
    EXPECT_EQ(fix("&macr;\\_(\xc3\xa3\xc2\x83\xc2\x84)_/&macr;"),
              "\xc2\xaf\\_(\xe3\x83\x84)_/\xc2\xaf");  // ¯\_(ツ)_/¯
    EXPECT_EQ(fix("\xef\xbc\xac\xef\xbc\xaf\xef\xbc\xb5\xef\xbc\xa4\xe3\x80\x80\xef\xbc\xae\xef\xbc\xaf"),
              "LOUD NO");
    EXPECT_EQ(fix("u\xc3\x8c\xcb\x86nicode"), "\xc3\xbcnicode");  // uÌˆnicode -> ünicode
    EXPECT_EQ(fix("\xef\xbb\xbfParty like\nit&rsquo;s 1999!"), "Party like\nit's 1999!");
    EXPECT_EQ(fix("<em>HTML entities &lt;3</em>"), "<em>HTML entities &lt;3</em>");
    EXPECT_EQ(fix("a < b\n&amp;"), "a < b\n&amp;");  // a '<' turns entities off for later lines too
    EXPECT_EQ(fix("&amp;\na < b"), "&\na < b");
    EXPECT_EQ(fix("\x1b[36;44mI'm blue\x1b[0m"), "I'm blue");
    EXPECT_EQ(fix("a\r\nb\rc\xe2\x80\xa8"
                  "d"),
              "a\nb\nc\nd");
    EXPECT_EQ(fix("\xef\xac\x81ne \xef\xac\x82ow \xc4\xb3"), "fine flow ij");
    EXPECT_EQ(fix("\xe2\x80\x98q\xe2\x80\x99 \xe2\x80\x9cq\xe2\x80\x9d"), "'q' \"q\"");
    EXPECT_EQ(fix("e\xcc\x81"), "\xc3\xa9");  // NFC
    EXPECT_EQ(fix("a\x01\x7f"
                  "b\xef\xbf\xbc"),
              "ab");
}

TEST(Ftfy, CasesFromFtfysOwnTestSuite) {
    // Inputs and fix_text outputs from python-ftfy's tests/test-cases/{synthetic,in-the-wild,
    // negative}.json (the cases ftfy 6.3.1 passes): UTF-8 read as Latin-1, Windows-1250/1251/1252,
    // MacRoman and cp437, one to three layers deep, CESU-8 emoji, lost bytes, mixed encodings,
    // the a-grave rules, and text that only looks like mojibake and must stay as it is.
    const std::vector<std::pair<std::string, std::string>> cases = {
        {"voilÃ le travail", "voilà le travail"},
        {"×‘×”×•×“×˘×”", "בהודעה"},
        {"×"
         "\xc2\x90"
         "×"
         "\xc2\x91"
         "×"
         "\xc2\x91"
         "×"
         "\xc2\x90",
         "אבבא"},
        {"Ø±Ø³Ø§Ù„Ø©", "رسالة"},
        {"I'm not such a fan of Charlotte Brontë…”", "I'm not such a fan of Charlotte Brontë…\""},
        {"Here's a control character: "
         "\x1a",
         "Here's a control character: "},
        {"!YO SÉ¡", "!YO SÉ¡"},
        {"â"
         "\xc2\x80"
         "\xc2\x9c"
         "mismatched quotes"
         "\xc2\x85"
         "\xc2\x94",
         "\"mismatched quotes…\""},
        {"â€œmismatched quotesâ€¦”", "\"mismatched quotes…\""},
        {"â€œlossy decodingâ€\ufffd", "\"lossy decoding\ufffd"},
        {"aoÃ»t", "août"},
        {"There are a lot of Ã’s in mojibake text", "There are a lot of Ã's in mojibake text"},
        {"He's Justinâ"
         "\xc2\x9d"
         "¤",
         "He's Justin❤"},
        {"âœ” No problems", "✔ No problems"},
        {"РґРѕСЂРѕРіРµ Р"
         "\xc2\x98"
         "Р·-РїРѕРґ #С„СѓС‚Р±РѕР»",
         "дороге Из-под #футбол"},
        {"Hi guys í\u00a0½í¸"
         "\xc2\x8d",
         "Hi guys 😍"},
        {"hihi RT username: â"
         "\xc2\x98"
         "ºí\u00a0½í¸"
         "\xc2\x98",
         "hihi RT username: ☺😘"},
        {"Ä°stanbul", "İstanbul"},
        {"Р С—РЎР‚Р С‘РЎРЏРЎвЂљР Р…Р С•РЎРѓРЎвЂљР С‘. РІСњВ¤", "приятности. ❤"},
        {"Iggy Pop (nÃƒÂ© Jim Osterberg)", "Iggy Pop (né Jim Osterberg)"},
        {"Direzione Pd, ok â"
         "\xc2\x80"
         "\xc2\x9c"
         "senza modifiche"
         "\xc2\x94"
         " all'Italicum.",
         "Direzione Pd, ok \"senza modifiche\" all'Italicum."},
        {"selamat berpuasa sob (Ã\u00a0Â¸â€¡'ÃŒâ‚¬Ã¢Å’Â£'ÃŒÂ"
         "\xc2\x81"
         ")Ã\u00a0Â¸â€¡",
         "selamat berpuasa sob (ง'\u0300⌣'\u0301)ง"},
        {"The Mona Lisa doesnÃƒÂ¢Ã¢â€šÂ¬Ã¢â€žÂ¢t have eyebrows.", "The Mona Lisa doesn't have eyebrows."},
        {"#╨┐╤Ç╨░╨▓╨╕╨╗╤î╨╜╨╛╨╡╨┐╨╕╤é╨░╨╜╨╕╨╡", "#правильноепитание"},
        {"Humanized HLA-DR4.RagKO.IL2RÎ³cKO.NOD (DRAG) mice sustain the complex vertebrate life cycle of "
         "Plasmodium falciparum malaria.",
         "Humanized HLA-DR4.RagKO.IL2RγcKO.NOD (DRAG) mice sustain the complex vertebrate life cycle of "
         "Plasmodium falciparum malaria."},
        {"It was namedÂ â€žscarsÂ´ stonesâ€ś after the rock-climbers who got hurt while climbing on it.",
         "It was named\u00a0\"scars´ stones\" after the rock-climbers who got hurt while climbing on it."},
        {"Ã€ tous mes frÃ¨res et soeurs dans la syriennetÃ© comme dans l’humanitÃ©, sans discrimination "
         "aucune, je vous souhaite bonne fÃªte Ø¹ÙŠØ¯ Ø³Ø¹ÙŠØ¯.Que la paix, la libertÃ©, l’Ã©galitÃ©, la "
         "fraternitÃ© et la dignitÃ© soient avec vous.Pardonnez ce ton un peu ecclÃ©siastique.",
         "À tous mes frères et soeurs dans la syrienneté comme dans l'humanité, sans discrimination aucune, "
         "je vous souhaite bonne fête عيد سعيد.Que la paix, la liberté, l'égalité, la fraternité et la "
         "dignité soient avec vous.Pardonnez ce ton un peu ecclésiastique."},
        {"NapĂ\u00adĹˇte nĂˇm !", "Napíšte nám !"},
        {"a bigger-than-expected Г‚ВЈ5.8bn rights issue to satisfy the new banking regulator",
         "a bigger-than-expected £5.8bn rights issue to satisfy the new banking regulator"},
        {"hotel $49 $Ì¶6Ì¶3Ì¶ updated 2018", "hotel $49 $\u03366\u03363\u0336 updated 2018"},
        {"Ã¢â€"
         "\xc2\x9d"
         "â€™(Ã¢Å’Â£Ã‹â€ºÃ¢Å’Â£)Ã¢â€"
         "\xc2\x9d"
         "Å½",
         "┒(⌣˛⌣)┎"},
        {"Ã¢â€\ufffdâ€™(Ã¢Å’Â£Ã‹â€ºÃ¢Å’Â£)Ã¢â€\ufffdÅ½", "\ufffd(⌣˛⌣)\ufffd"},
        {"The ICR has been upgraded to â€œbb+â€? from â€œbbâ€?",
         "The ICR has been upgraded to \"bb+\ufffd from \"bb\ufffd"},
        {"I just figured out how to tweet emojis! â"
         "\xc2\x9a"
         "½í\u00a0½í¸"
         "\xc2\x80"
         "í\u00a0½í¸"
         "\xc2\x81"
         "í\u00a0½í¸"
         "\xc2\x82"
         "í\u00a0½í¸"
         "\xc2\x86"
         "í\u00a0½í¸"
         "\xc2\x8e"
         "í\u00a0½í¸"
         "\xc2\x8e"
         "í\u00a0½í¸"
         "\xc2\x8e"
         "í\u00a0½í¸"
         "\xc2\x8e",
         "I just figured out how to tweet emojis! ⚽😀😁😂😆😎😎😎😎"},
        {"Campeonatos > III DivisÃ£o - SÃ©rie F > Jornadas Classificação",
         "Campeonatos > III Divisão - Série F > Jornadas Classificação"},
        {"izum „bootstrap load“ koji je korišteǌem polisilicijskog sloja proizveo dovoǉno dobre kondenzatore "
         "na čipu",
         "izum \"bootstrap load\" koji je korištenjem polisilicijskog sloja proizveo dovoljno dobre "
         "kondenzatore na čipu"},
        {"wei√ü", "weiß"},
        {"ART TRIP Ã\u00a0 l'office de tourisme", "ART TRIP à l'office de tourisme"},
        {"This is signiп¬Ѓcantly lower than the respective share",
         "This is significantly lower than the respective share"},
        {"Ã perturber la rÃ©flexion des thÃ©ologiens jusqu'Ã nos jours",
         "à perturber la réflexion des théologiens jusqu'à nos jours"},
        {"com especial atenÃ§Ã£o Ã s crianÃ§as", "com especial atenção às crianças"},
        {"La rГ©gion de Dnepropetrovsk se trouve Г lвЂ™ouest de lвЂ™Ukraine",
         "La région de Dnepropetrovsk se trouve à l'ouest de l'Ukraine"},
        {"eliminado o antÃ\u00adgeno e mantidos os nÃ\u00adveis de anticorpos, surgem as condiÃ§Ãµes "
         "necessÃ¡rias ao estabelecimento do granuloma, semelhante Ã quele observado nas lesÃµes por "
         "imunocomplexo em excesso de anticorpos",
         "eliminado o antígeno e mantidos os níveis de anticorpos, surgem as condições necessárias ao "
         "estabelecimento do granuloma, semelhante àquele observado nas lesões por imunocomplexo em excesso "
         "de anticorpos"},
        {"CÃ\u00a0nan nan GÃ\u00a0idheal", "Cànan nan Gàidheal"},
        {"S&P Confirms UkrsotsbankвЂ™s вЂњB-вЂњ Rating", "S&P Confirms Ukrsotsbank's \"B-\" Rating"},
        {"10Î&frac14;s", "10μs"},
        {"Merci de t‚Äö√†√∂¬¨¬©l‚Äö√†√∂¬¨¬©charger le plug-in Flash Player 8",
         "Merci de télécharger le plug-in Flash Player 8"},
        {"Engkau masih yg terindah, indah di dalam hatikuâ™«~",
         "Engkau masih yg terindah, indah di dalam hatiku♫~"},
        {"Ningboï¼ŒChina", "Ningbo,China"},
        {"Bremer/Mccoy – DrÃ¥ber", "Bremer/Mccoy – DrÃ¥ber"},
        {"4288×…", "4288×…"},
        {"``toda produzida pronta pra assa aí´´", "``toda produzida pronta pra assa aí´´"},
        {"Join ZZAJÉ’s Official Fan List and receive news, events, and more!",
         "Join ZZAJÉ's Official Fan List and receive news, events, and more!"},
        {"L’épisode 8 est trop fou ouahh", "L'épisode 8 est trop fou ouahh"},
        {"OK??:(   `¬´    ):", "OK??:(   `¬´    ):"},
        {"∆°", "∆°"},
        {"SELKÄ\u00a0EDELLÄ\u00a0MAAHAN via @YouTube", "SELKÄ\u00a0EDELLÄ\u00a0MAAHAN via @YouTube"},
        {"Offering 5×£35 pin ups", "Offering 5×£35 pin ups"},
        {"C'est vrai que nous n'en avons pas encore beaucoup parlé"
         "\xc2\x85"
         " Tu sais, ça fait de nombreuses années",
         "C'est vrai que nous n'en avons pas encore beaucoup parlé… Tu sais, ça fait de nombreuses années"},
        {"C O N C L U S Ã O", "C O N C L U S Ã O"},
        {"(-1/2)! = √π", "(-1/2)! = √π"},
        {"├┤a┼┐a┼┐a┼┐a┼┐a", "├┤a┼┐a┼┐a┼┐a┼┐a"},
    };
    for (const auto& [original, fixed] : cases) EXPECT_EQ(fix(original), fixed) << original;
}

TEST(ClipClean, CollapsesWhitespaceAndLowers) {
    EXPECT_EQ(clip_clean_text("  A\tPERSON\n\n walks\xc2\xa0"
                              "FAST  "),
              U"a person walks fast");
    EXPECT_EQ(clip_clean_text("zero\xe2\x80\x8bwidth"), U"zero\u200Bwidth");  // U+200B is not \s
    EXPECT_EQ(clip_clean_text("x &amp;amp;amp; y < z"), U"x &amp; y < z");
    EXPECT_EQ(clip_clean_text("x &amp;amp;amp; y"), U"x & y");
}

TEST(ClipPretokenize, FollowsClipsPattern) {
    const auto pieces = [](std::u32string_view t) {
        std::vector<std::string> out;
        for (const auto& p : clip_pretokenize(t)) out.push_back(encode_utf8(p));
        return out;
    };
    EXPECT_EQ(
        pieces(U"a person's 'twice' rock'n'roll"),
        (std::vector<std::string>{"a", "person", "'s", "'t", "wice", "'", "rock", "'", "n", "'", "roll"}));
    EXPECT_EQ(pieces(U"12:30 <|endoftext|>x!?<|"),
              (std::vector<std::string>{"1", "2", ":", "3", "0", "<|endoftext|>", "x", "!?<|"}));
    EXPECT_EQ(pieces(U"caf\u00E9 \U0001F44D\U0001F44D 3\u00BD"),
              (std::vector<std::string>{"caf\xc3\xa9", "\xf0\x9f\x91\x8d\xf0\x9f\x91\x8d", "3", "\xc2\xbd"}));
    EXPECT_EQ(pieces(U"\u017Fome '\u017F"),
              (std::vector<std::string>{"\xc5\xbfome", "'\xc5\xbf"}));  // long s ~ s
    // U+0345 matches no alternative under IGNORECASE (its case variant is a letter): skipped.
    EXPECT_EQ(pieces(U"a\u0345b !\u0345? \u2160x"),
              (std::vector<std::string>{"a", "b", "!", "?", "\xe2\x85\xa0", "x"}));
}

TEST(Mojibake, BadnessRules) {
    EXPECT_TRUE(is_mojibake(U"\u00C3\u00A9"));  // Ã©
    EXPECT_TRUE(is_mojibake(U"x\u0080"));       // a C1 control
    EXPECT_FALSE(is_mojibake(U"caf\u00E9"));
    EXPECT_FALSE(is_mojibake(U"\u00BD turn"));
    EXPECT_TRUE(is_mojibake(U"\u00C3 la"));  // ^[ÃÂ][ ]
    EXPECT_FALSE(is_mojibake(U"x\u00C3la"));
}

}  // namespace
}  // namespace phasefusion::text
